"""The thesis's criteria (Table 6-1, C-1 … C-9) with its own scores for ShowFace (Table 6-3, by
opinion, 0-4) beside what this ShowFace measured: a number where a measure exists, "not measured"
where none does."""
from __future__ import annotations

NOT_MEASURED = "not measured"

CRITERIA = [  # code, name, the thesis's score for ShowFace (Table 6-3)
    ("C-1", "Realism", 2.3), ("C-2", "Graphic capabilities", 3), ("C-3", "Speech generation", 2),
    ("C-4", "Timeliness", 2), ("C-5", "Descriptiveness", 4), ("C-6", "Compatibility", 4),
    ("C-7", "Modularity", 4), ("C-8", "Computational simplicity and efficiency", 3),
    ("C-9", "Input requirements", 3),
]


def _realism(r: dict) -> list[str]:
    ps = r["per_state"]
    states = [s for s in r["states"] if "fix" in ps[s]]
    if not states:
        return []
    pair = lambda key, fmt: ", ".join(f"{s.replace('_', ' ')} {ps[s]['fix'][key]:{fmt}}/"
                                      f"{ps[s]['none'][key]:{fmt}}" for s in states)
    return [f"eq. 6.2 feature distance (IOD, fix/untransformed): {pair('feature_D_iod', '.3f')}",
            f"eq. 6.1 regional 1-SSIM (fix/untransformed): {pair('image_D', '.2f')}",
            "geometric validity (fix): " + ", ".join(
                f"{s.replace('_', ' ')} {100 * ps[s]['fix']['validity_pass']:.0f}%" for s in states)]


def rows(realism: dict | None = None, lipsync: dict | None = None,
         timeliness: dict | None = None) -> list[dict]:
    """One row per criterion: code, name, thesis score, measured (text), where it comes from."""
    m: dict[str, list[str]] = {c: [] for c, _, _ in CRITERIA}
    if realism:
        m["C-1"] += _realism(realism)
        people = len(realism["subjects"])
        m["C-2"].append(f"personalization: FTFs learned on other people applied to {people} IMM "
                        f"people in {len(realism['states'])} states "
                        f"({', '.join(realism['states'])})")
    if lipsync:
        s = lipsync["summary"]
        m["C-1"].append(f"lip-sync: mouth-opening correlation {s['correlation']:.2f}, lag "
                        f"{s['lag_frames']:+.1f} frames")
        sqm = s["cepstral_espeak"] / s["cepstral_diphone"]
        sds = lipsync["voice"]["train_seconds"]
        m["C-3"].append(f"cepstral distance to the speaker: diphone voice {s['cepstral_diphone']:.2f}"
                        f", eSpeak {s['cepstral_espeak']:.2f} (ratio "
                        f"{s['cepstral_diphone'] / s['cepstral_espeak']:.2f}); bank "
                        f"{lipsync['voice']['diphones']} diphones from "
                        f"{len(lipsync['train'])} clips ({sds:.0f} s); eq. 6.3 SEM = SQM / SDS "
                        f"= {sqm:.2f} / {sds:.0f} s = {sqm / sds:.3f} per s (SC = 1, SQM = eSpeak's "
                        "distance over the diphone voice's, SDS = seconds of recorded speech)")
        m["C-4"].append(f"lip-sync lag {s['lag_frames']:+.1f} frames at {lipsync['fps']} fps")
        m["C-9"].append(f"per character: 1 photo ({lipsync['base']['clip']} frame "
                        f"{lipsync['base']['frame']}) + {lipsync['voice']['train_seconds']:.0f} s "
                        "of the speaker's recorded speech with transcripts")
    if timeliness:
        fps = timeliness["fps"]
        parts = [f"{g} {size}px {v:.1f} fps" for g, by in fps.items() for size, v in by.items()]
        m["C-4"].append("; ".join(parts))
        m["C-4"].append(f"real-time factor {timeliness['render']['real_time_factor']:.2f} "
                        f"(render {timeliness['render']['size']}px, <1 is faster than real time)")
        ms = 1000.0 / fps["fix"][str(timeliness["render"]["size"])] \
            if str(timeliness["render"]["size"]) in fps.get("fix", {}) else None
        if ms is not None:
            m["C-8"].append(f"{ms:.0f} ms per new frame at {timeliness['render']['size']}px "
                            f"on {timeliness['machine']['cpu']} (thesis: 150 ms on a 1 GHz PC)")
        kinds: dict[str, int] = {}
        for st in timeliness["inputs"].get("ftf_states", []):
            kinds[st.split(":")[0]] = kinds.get(st.split(":")[0], 0) + 1
        if kinds:
            m["C-2"].append("actions in the demo character's FTF library: " + ", ".join(
                f"{n} {k}" for k, n in sorted(kinds.items())) + " (talking, expressions, head moves)")
        m["C-9"].append(f"FTF library {timeliness['inputs']['ftf_files']} files, "
                        f"{timeliness['inputs']['ftf_bytes'] / 1024:.0f} KiB; base photo "
                        f"{timeliness['inputs']['base_pixels']} pixels")
    return [{"code": c, "name": n, "thesis_score": t,
             "measured": "; ".join(m[c]) if m[c] else NOT_MEASURED} for c, n, t in CRITERIA]


def markdown(table: list[dict]) -> str:
    lines = ["| Criterion | | Thesis score (Table 6-3, opinion 0-4) | Measured by ShowFace |",
             "|---|---|---|---|"]
    for r in table:
        lines.append(f"| {r['code']} | {r['name']} | {r['thesis_score']} | {r['measured']} |")
    return "\n".join(lines)
