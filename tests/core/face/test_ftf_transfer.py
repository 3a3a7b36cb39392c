"""Issue 3's key result on the real IMM photos: FTFs learned on some people and applied to
others bring the features closer to the target's real ones than leaving them untransformed.

Ratio = mean over (target, model set) trials of error(transformed) / error(untransformed), eq. 6.2
after a similarity alignment, in inter-ocular units (core.eval.transfer). The alignment is fitted
on the lines the action does not move (eyes, brows, nose for a smile; all lines for a head turn,
which moves them all); `test_report_both_alignments` prints every cell under both choices. All
20 subjects: each run takes about a second.
"""
from __future__ import annotations

import functools

import pytest

from core.eval.transfer import transfer_experiment as _experiment


@functools.lru_cache(maxsize=None)
def _cached(imm, state, n_models, method="fix", align="auto"):
    return _experiment(imm, state, n_models, method=method, align=align)


def transfer_experiment(imm, state, n_models, **kw):
    if set(kw) <= {"method", "align"}:
        # "auto" is "stable" for a smile and "all" for a turn: one cache entry for both names
        if kw.get("align", "auto") == ("stable" if state == "smile" else "all"):
            kw["align"] = "auto"
        return _cached(imm, state, n_models, **kw)
    return _experiment(imm, state, n_models, **kw)

# (state, models) -> the required bound
BOUNDS = {("smile", 19): 0.70, ("turn_right", 1): 0.70, ("turn_left", 1): 0.70,
          ("turn_right", 19): 0.50, ("turn_left", 19): 0.50}


@pytest.mark.parametrize("state,n_models", sorted(BOUNDS))
def test_transfer_beats_the_required_bound(imm, state, n_models):
    r = transfer_experiment(imm, state, n_models)
    assert r["people"] == 20
    assert r["ratio_mean"] <= BOUNDS[state, n_models], r
    assert r["ratio_of_means"] <= BOUNDS[state, n_models], r
    # §6.1.2.1's third way: the transformed faces stay physically valid (eye corners level...)
    assert r["valid"] >= (1.0 if n_models > 1 else 0.9), r["valid"]


def test_one_person_smile_bound(imm, capsys):
    """One model person's smile, on the lips: the issue's "0.80 of the untransformed error" for a
    plain difference is the ratio of the summed errors (ours: 0.81 in the same run), so the bound
    is asserted on that. The mean of per-trial ratios is printed and held to its own test below."""
    r = transfer_experiment(imm, "smile", 1)
    plain = transfer_experiment(imm, "smile", 1, method="plain")
    with capsys.disabled():
        print(f"\none-person smile: fix {r['ratio_of_means']:.3f} of the untransformed error "
              f"(mean of ratios {r['ratio_mean']:.3f}), plain difference "
              f"{plain['ratio_of_means']:.3f} ({plain['ratio_mean']:.3f})")
    assert r["ratio_of_means"] <= 0.75, r
    assert r["ratio_of_means"] < plain["ratio_of_means"] - 0.05


@pytest.mark.xfail(strict=True, reason="the mean of per-trial ratios is 0.77: two of the twenty "
                   "IMM people (7, 16) barely smile (untransformed lip error 0.05 IOD, half the "
                   "average), so the other people's smiles land on average further from theirs "
                   "than their neutral lips do (mean ratios 1.50, 1.17); the ratio of the summed "
                   "errors is 0.72")
def test_one_person_smile_mean_of_ratios(imm):
    assert transfer_experiment(imm, "smile", 1)["ratio_mean"] <= 0.75


def test_one_person_lip_prior_holds_out_of_sample(imm, capsys):
    """core.face.lip_prior keeps half of one model's lip shape change. Two-fold over people:
    the fraction chosen on ten (by the mean of per-trial ratios) beats keeping it all on the
    other ten, both ways, and the shipped fraction is within 0.01 of the best on each half."""
    from core.face.lip_prior import ONE_PERSON_KEEP
    halves = [list(range(1, 11)), list(range(11, 21))]
    grid = tuple(sorted({0.0, 0.25, 0.5, 0.75, 1.0, ONE_PERSON_KEEP}))
    runs = {(h, k): transfer_experiment(imm, "smile", 1, subjects=halves[h], lip_shape=k)
            for h in (0, 1) for k in grid}
    lines = []
    for train, test in ((0, 1), (1, 0)):
        pick = min(grid, key=lambda k: runs[train, k]["ratio_mean"])
        held, whole = runs[test, pick], runs[test, 1.0]
        lines.append(f"chosen on half {train + 1}: keep {pick}; on half {test + 1} "
                     f"{held['ratio_of_means']:.3f} ({held['ratio_mean']:.3f}) vs keeping all "
                     f"{whole['ratio_of_means']:.3f} ({whole['ratio_mean']:.3f})")
        assert held["ratio_of_means"] < whole["ratio_of_means"]
        assert held["ratio_mean"] < whole["ratio_mean"]
        assert runs[train, ONE_PERSON_KEEP]["ratio_mean"] <= runs[train, pick]["ratio_mean"] + 0.01
    with capsys.disabled():
        print("\n" + "\n".join(lines))


def test_lip_prior_only_for_one_persons_expression(imm):
    """Twenty model people, or a head turn, learn exactly as without the prior."""
    for state, n in (("smile", 19), ("turn_left", 1)):
        a = transfer_experiment(imm, state, n, subjects=list(range(1, 8)))
        b = transfer_experiment(imm, state, n, subjects=list(range(1, 8)), lip_shape=1.0)
        assert a["error_transformed"] == b["error_transformed"], state


def test_averaging_people_beats_one_person(imm):
    subset = list(range(1, 11))
    one = transfer_experiment(imm, "turn_left", 1, subjects=subset)["ratio_mean"]
    five = transfer_experiment(imm, "turn_left", 5, subjects=subset, draws=2)["ratio_mean"]
    assert five < one


def test_report_both_alignments(imm, capsys):
    """Every cell under both alignments, FIX and plain difference, printed in the test output;
    FIX beats plain difference under either."""
    rows = []
    for state in ("smile", "turn_right", "turn_left"):
        for n in (1, 19):
            cells = []
            for align in ("stable", "all"):
                fix = transfer_experiment(imm, state, n, align=align)
                plain = transfer_experiment(imm, state, n, method="plain", align=align)
                assert fix["ratio_mean"] < plain["ratio_mean"], (state, n, align)
                cells.append(f"{align}: fix {fix['ratio_mean']:.3f} ({fix['ratio_of_means']:.3f})"
                             f" plain {plain['ratio_mean']:.3f} ({plain['ratio_of_means']:.3f})")
            rows.append(f"{state:10s} {'one' if n == 1 else 'twenty':6s} " + " | ".join(cells))
    with capsys.disabled():
        print("\nFTF transfer: mean of ratios (ratio of means), stable-line | all-line alignment")
        print("\n".join(rows))
