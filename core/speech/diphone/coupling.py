"""Optimal coupling of diphones (thesis §5.2, Figure 5-6).

Diphone a ends and diphone b begins in the same phoneme; both carry extra margin there. Moving
256-point windows over a's tail and b's head are compared, and a is cut at ta, b at tb where the
windows centred on them are most alike, so the signal after the join continues as a would have:
  - "time": normalized squared difference of the samples (phase-exact, sensitive to noise);
  - "fft": distance of log-magnitude spectra (robust to noise), then the cut in b is moved by
    at most a pitch period to the best time-domain match, so the waveforms meet in phase.
Neighbours from the same recording join at their nominal points: that is the recorded signal.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.speech.diphone.bank import CONTEXT, Diphone

WINDOW = 256
MAX_MOVE_MS = 25.0       # how far a cut may move from its phoneme's centre
SEARCH_ROOM = 0.8         # how far toward the phoneme boundary a cut may move, as a fraction
NEAR_WEIGHT = 0.05        # a faint preference for cuts near the nominal centres


@dataclass(frozen=True)
class Join:
    cut_a: int            # a is kept up to here (index into a.audio)
    cut_b: int            # b is kept from here (index into b.audio)
    distance: float       # the search's window distance at the chosen cuts
    searched: bool


def cut_ranges(a: Diphone, b: Diphone, max_samples: int | None = None) -> tuple[range, range]:
    """Candidate cuts: a's tail around its nominal end, b's head around its nominal start."""
    room_a = int(SEARCH_ROOM * (a.end - a.boundary))
    room_b = int(SEARCH_ROOM * (b.boundary - b.start))
    before_a, after_a = min(room_a, a.margin_after), a.margin_after
    before_b, after_b = b.margin_before, min(room_b, b.margin_before)
    if max_samples is not None:
        before_a, after_a = min(before_a, max_samples), min(after_a, max_samples)
        before_b, after_b = min(before_b, max_samples), min(after_b, max_samples)
    return range(a.end - before_a, a.end + after_a + 1), range(b.start - before_b, b.start + after_b + 1)


def _windows(audio: np.ndarray, centres: np.ndarray, size: int = WINDOW) -> np.ndarray:
    padded = np.pad(audio, size)
    idx = centres[:, None] + size - size // 2 + np.arange(size)[None]
    return padded[idx].astype(np.float64)


def _time_cost(wa: np.ndarray, wb: np.ndarray) -> np.ndarray:
    ea, eb = (wa * wa).sum(1), (wb * wb).sum(1)
    return (ea[:, None] + eb[None] - 2.0 * wa @ wb.T) / (ea[:, None] + eb[None] + 1e-9)


def _spectra(w: np.ndarray) -> np.ndarray:
    return np.log(np.abs(np.fft.rfft(w * np.hanning(w.shape[1]), axis=1)) + 1e-4)


def _spectral_cost(wa: np.ndarray, wb: np.ndarray) -> np.ndarray:
    sa, sb = _spectra(wa), _spectra(wb)
    sq = (sa * sa).sum(1)[:, None] + (sb * sb).sum(1)[None] - 2.0 * sa @ sb.T
    return np.sqrt(np.maximum(sq, 0.0) / sa.shape[1])


def _nearness(ca: np.ndarray, cb: np.ndarray, a_nominal: int, b_nominal: int, scale: float) -> np.ndarray:
    off = np.abs(ca - a_nominal)[:, None] + np.abs(cb - b_nominal)[None]
    return NEAR_WEIGHT * scale * off / max(1.0, float(off.max()))


def _best(cost: np.ndarray, ca: np.ndarray, cb: np.ndarray) -> tuple[int, int, float]:
    i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
    return int(ca[i]), int(cb[j]), float(cost[i, j])


def search_coupling(a: Diphone, b: Diphone, domain: str = "fft", step: int | None = None,
                    window: int = WINDOW, sample_rate: int = 22050,
                    max_ms: float = MAX_MOVE_MS) -> Join:
    """The coupling point for a then b: where to cut each (see the module docstring)."""
    if b.follows(a):
        return Join(a.end, b.start, 0.0, False)
    ra, rb = cut_ranges(a, b, int(max_ms * sample_rate / 1000.0))
    if domain not in ("time", "fft"):
        raise ValueError(f"coupling domain must be 'time' or 'fft', not {domain!r}")
    coarse = step or (4 if domain == "time" else 16)
    ca, cb = np.array(ra[::coarse]), np.array(rb[::coarse])
    wa, wb = _windows(a.audio, ca, window), _windows(b.audio, cb, window)
    raw = _time_cost(wa, wb) if domain == "time" else _spectral_cost(wa, wb)
    ta, tb, _ = _best(raw + _nearness(ca, cb, a.end, b.start, float(np.median(raw))), ca, cb)
    # fine pass: 1-point moves of b's cut (a pitch period for "fft", the coarse step for "time")
    reach = coarse if domain == "time" else int(sample_rate / 160)
    fine_b = np.array([t for t in range(tb - reach, tb + reach + 1) if rb.start <= t < rb.stop])
    if domain == "time":
        fine_a = np.array([t for t in range(ta - reach, ta + reach + 1) if ra.start <= t < ra.stop])
    else:
        fine_a = np.array([ta])
    wa, wb = _windows(a.audio, fine_a, window), _windows(b.audio, fine_b, window)
    cost = _time_cost(wa, wb)
    if domain == "fft":  # phase by the samples, but without losing the spectral match
        spectral = _spectral_cost(wa, wb)
        cost = cost / (np.median(cost) + 1e-9) + spectral / (np.median(spectral) + 1e-9)
    ta, tb, d = _best(cost, fine_a, fine_b)
    return Join(ta, tb, d, True)


def nominal_coupling(a: Diphone, b: Diphone) -> Join:
    """No search: cut both at their nominal centres."""
    return Join(a.end, b.start, 0.0, False)


def concatenate(units: list[Diphone], joins: list[Join], crossfade: int = 32,
                gaps: list[int] | None = None) -> tuple[np.ndarray, list[int], list[int]]:
    """Join units at the given cuts with a short crossfade; `gaps[k]` zeros are put into join k
    (a long pause). Returns the audio, the output position of each join, and of each unit's
    phoneme boundary."""
    h = max(0, min(crossfade // 2, CONTEXT))
    cuts_in = [units[0].start] + [j.cut_b for j in joins]
    cuts_out = [j.cut_a for j in joins] + [units[-1].end]
    gaps = gaps or [0] * len(joins)
    lengths = [max(0, o - i) for i, o in zip(cuts_in, cuts_out)]
    total = sum(lengths) + sum(gaps)
    out = np.zeros(total + 2 * h, np.float64)
    ramp = np.linspace(0.0, 1.0, 2 * h + 2)[1:-1] if h else np.zeros(0)
    pos, join_pos, bound_pos = 0, [], []
    for k, (u, ci, n) in enumerate(zip(units, cuts_in, lengths)):
        first, last = k == 0, k == len(units) - 1
        piece = u.audio[ci - h:ci + n + h].astype(np.float64)
        if len(piece) < n + 2 * h:
            piece = np.pad(piece, (0, n + 2 * h - len(piece)))
        if h and not first:
            piece[:2 * h] *= ramp
        if h and not last:
            piece[-2 * h:] *= ramp[::-1]
        out[pos:pos + len(piece)] += piece
        bound_pos.append(pos + (u.boundary - ci))
        pos += n
        if not last:
            pos += gaps[k]
            join_pos.append(pos)
    return out[h:h + total].astype(np.float32), join_pos, bound_pos


def _mel_db(w: np.ndarray, sample_rate: int) -> np.ndarray:
    """Mel-band levels (dB) of Hann-windowed rows: the spectral envelope, not the harmonics."""
    from core.speech.mfcc import mel_filterbank  # noqa: PLC0415

    power = np.abs(np.fft.rfft(w * np.hanning(w.shape[1]), axis=1)) ** 2
    return 10.0 * np.log10(power @ mel_filterbank(sample_rate, w.shape[1], 20).T + 1e-9)


def join_mismatch(a: Diphone, b: Diphone, join: Join, sample_rate: int = 22050,
                  window: int = WINDOW) -> dict:
    """How far the signal after the join is from the natural continuation of a (and the signal
    before it from the natural past of b): the normalized squared sample difference ("wave",
    0 = the same waveform, 1 = unrelated) and the mel-spectral difference in dB ("spectral")."""
    ta, tb = np.array([join.cut_a]), np.array([join.cut_b])
    half = window // 2
    after = _time_cost(_windows(a.audio, ta + half, window), _windows(b.audio, tb + half, window))
    before = _time_cost(_windows(a.audio, ta - half, window), _windows(b.audio, tb - half, window))
    ma = _mel_db(_windows(a.audio, ta, window), sample_rate)
    mb = _mel_db(_windows(b.audio, tb, window), sample_rate)
    return {"wave": float(0.5 * (after[0, 0] + before[0, 0])),
            "spectral": float(np.sqrt(np.mean((ma - mb) ** 2)))}


def join_discontinuity(audio: np.ndarray, positions: list[int], sample_rate: int = 22050,
                       window: int = WINDOW) -> dict:
    """How abrupt the joins are in the output signal: the mel-spectral distance (dB) between
    the 256 samples before and the 256 after each join."""
    x = np.asarray(audio, np.float64)
    spectral = []
    for p in positions:
        if p - window < 0 or p + window > len(x):
            continue
        m = _mel_db(np.stack([x[p - window:p], x[p:p + window]]), sample_rate)
        spectral.append(float(np.sqrt(np.mean((m[0] - m[1]) ** 2))))
    return {"joins": len(spectral), "spectral_db": float(np.mean(spectral)) if spectral else 0.0}
