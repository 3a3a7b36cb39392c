"""The diphone bank: diphones cut from recordings of one person, centre to centre with margins,
power- and pitch-normalized when the bank is built (thesis §5.2), saved as a voice folder.

A voice folder holds `voice.json` (the index: one entry per diphone with its phonemes, where its
nominal start, phoneme boundary and end are, and where it came from; plus the build report) and
`diphones.npz` (all diphone audio, float32, end to end).
"""
from __future__ import annotations

import json
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from core.atomic import atomic_path, write_text_atomic
from core.errors import ShowFaceError
from core.speech.audio_io import resample
from core.speech.diphone.align import align_recording
from core.speech.diphone.classes import PAUSE, is_pause
from core.speech.diphone.grid import Recording
from core.speech.types import Phoneme

FORMAT = "showface.diphone-voice/1"
INDEX_NAME, AUDIO_NAME = "voice.json", "diphones.npz"
BANK_RATE = 22050
MARGIN_MS = 25.0          # extra audio beyond each nominal end, for the coupling search
CONTEXT = 128             # half a 256-point window more, so windows centred on a cut fit
PAUSE_HALF_MS = 60.0      # how much of a pause a diphone keeps
SPEECH_RMS = 0.08         # every recording's speech is brought to this level first


@dataclass
class Diphone:
    """Audio from the centre of `left` to the centre of `right`, with margins on both sides.

    `start`, `boundary` and `end` index `audio`: the nominal start (centre of left), the phoneme
    boundary, and the nominal end (centre of right). `margin_before` samples before start and
    `margin_after` after end are cut candidates; CONTEXT more samples lie beyond them."""

    left: str
    right: str
    audio: np.ndarray
    start: int
    boundary: int
    end: int
    margin_before: int
    margin_after: int
    source: str = ""
    position: int = 0     # its index among its recording's diphones (neighbours join perfectly)

    @property
    def key(self) -> str:
        return f"{self.left}-{self.right}"

    def follows(self, other: "Diphone") -> bool:
        """True when this diphone came right after `other` in the same recording."""
        return self.source == other.source and self.position == other.position + 1


@dataclass
class BankReport:
    recordings: int = 0
    failed: list[str] = field(default_factory=list)     # "name: why" for recordings left out
    found: dict[str, int] = field(default_factory=dict)  # diphone key -> instances
    missing: list[str] = field(default_factory=list)     # pairs of the bank's phonemes it lacks
    phonemes: list[str] = field(default_factory=list)

    def summary(self) -> str:
        total = len(self.found) + len(self.missing)
        return (f"{self.recordings} recordings, {len(self.phonemes)} phonemes, "
                f"{len(self.found)} diphones found ({sum(self.found.values())} instances), "
                f"{len(self.missing)} of {total} phoneme pairs missing"
                + (f", {len(self.failed)} recordings failed" if self.failed else ""))


@dataclass
class DiphoneBank:
    sample_rate: int
    diphones: list[Diphone]
    name: str = "diphone voice"
    report: BankReport = field(default_factory=BankReport)

    def __post_init__(self):
        self.index: dict[str, list[int]] = {}
        for i, d in enumerate(self.diphones):
            self.index.setdefault(d.key, []).append(i)

    def lookup(self, left: str, right: str) -> list[Diphone]:
        return [self.diphones[i] for i in self.index.get(f"{left}-{right}", [])]

    def keys(self) -> list[tuple[str, str]]:
        return [tuple(k.split("-", 1)) if not k.startswith("-") else ("-", k[2:]) for k in self.index]

    # ---- the voice folder -------------------------------------------------------------
    def save(self, folder: str | Path) -> None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        entries, offset = [], 0
        for d in self.diphones:
            entries.append({"left": d.left, "right": d.right, "offset": offset, "length": len(d.audio),
                            "start": d.start, "boundary": d.boundary, "end": d.end,
                            "margin_before": d.margin_before, "margin_after": d.margin_after,
                            "source": d.source, "position": d.position})
            offset += len(d.audio)
        audio = (np.concatenate([d.audio for d in self.diphones]) if self.diphones
                 else np.zeros(0, np.float32)).astype(np.float32)
        with atomic_path(folder / AUDIO_NAME, suffix=".npz") as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, audio=audio)
        index = {"format": FORMAT, "name": self.name, "sample_rate": self.sample_rate,
                 "diphones": entries, "report": asdict(self.report)}
        write_text_atomic(folder / INDEX_NAME, json.dumps(index, indent=0))

    @classmethod
    def load(cls, folder: str | Path) -> "DiphoneBank":
        folder = Path(folder)
        index_path = folder / INDEX_NAME
        if not index_path.is_file():
            raise ShowFaceError(f"not a diphone voice folder (no {INDEX_NAME})", file=folder,
                                hint="build one with `showface voice build DIR -o VOICE`")
        try:
            index = json.loads(index_path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ShowFaceError(f"the voice index is not valid JSON: {exc}", file=index_path) from None
        if not isinstance(index, dict) or index.get("format") != FORMAT:
            raise ShowFaceError(f"not a ShowFace diphone voice (format is not {FORMAT})", file=index_path)
        try:
            with np.load(folder / AUDIO_NAME) as npz:
                audio = npz["audio"].astype(np.float32)
        except (OSError, KeyError, ValueError) as exc:
            raise ShowFaceError(f"cannot read the voice audio: {exc}", file=folder / AUDIO_NAME,
                                hint="rebuild the voice") from None
        diphones = []
        try:
            for e in index["diphones"]:
                clip = audio[e["offset"]:e["offset"] + e["length"]]
                if len(clip) != e["length"]:
                    raise ShowFaceError("the voice audio is shorter than its index says",
                                        file=folder / AUDIO_NAME, hint="rebuild the voice")
                diphones.append(Diphone(e["left"], e["right"], clip, int(e["start"]), int(e["boundary"]),
                                        int(e["end"]), int(e["margin_before"]), int(e["margin_after"]),
                                        str(e.get("source", "")), int(e.get("position", 0))))
            report = BankReport(**index.get("report", {}))
            return cls(int(index["sample_rate"]), diphones, str(index.get("name", folder.name)), report)
        except (KeyError, TypeError) as exc:
            raise ShowFaceError(f"the voice index is missing a field ({exc})", file=index_path,
                                hint="rebuild the voice") from None


# ---- cutting ------------------------------------------------------------------------------
def _centre(p: Phoneme, as_left: bool) -> float:
    """Where a diphone starts (as_left) or ends inside phoneme p, in ms. A pause keeps only
    PAUSE_HALF_MS next to the speech."""
    if is_pause(p.symbol):
        half = min(0.5 * (p.end_ms - p.start_ms), PAUSE_HALF_MS)
        return p.end_ms - half if as_left else p.start_ms + half
    return 0.5 * (p.start_ms + p.end_ms)


def cut_diphones(audio: np.ndarray, sr: int, phonemes: list[Phoneme], source: str = "",
                 margin_ms: float = MARGIN_MS) -> list[Diphone]:
    """Every neighbouring pair of phonemes as a diphone, centre to centre, with margins."""
    out = []
    to_i = lambda ms: int(round(ms * sr / 1000.0))  # noqa: E731
    margin = to_i(margin_ms)
    for k in range(len(phonemes) - 1):
        a, b = phonemes[k], phonemes[k + 1]
        if is_pause(a.symbol) and is_pause(b.symbol):
            continue
        s, bd, e = to_i(_centre(a, True)), to_i(a.end_ms), to_i(_centre(b, False))
        before = min(margin, int(0.8 * (s - to_i(a.start_ms))))
        after = min(margin, int(0.8 * (to_i(b.end_ms) - e)))
        lo, hi = s - before - CONTEXT, e + after + CONTEXT
        clip = audio[max(lo, 0):max(0, min(hi, len(audio)))]
        clip = np.pad(clip, (max(0, -lo), max(0, hi - len(audio))))  # zeros past the recording's ends
        if not (0 <= s - lo < bd - lo < e - lo):
            continue
        out.append(Diphone(a.symbol, b.symbol, clip.astype(np.float32), s - lo, bd - lo, e - lo,
                           max(before, 0), max(after, 0), source, k))
    return out


# ---- normalization ------------------------------------------------------------------------
def _edge_rms(d: Diphone, at: int, sr: int) -> float:
    h = sr // 100
    seg = d.audio[max(0, at - h):at + h].astype(np.float64)
    return float(np.sqrt(np.mean(seg ** 2) + 1e-12))


def normalize_power(diphones: list[Diphone], sr: int) -> None:
    """Scale each diphone so its edges have the median level of their phoneme across the bank:
    a gain ramp from the left edge's gain to the right edge's (pauses take the other side's)."""
    levels: dict[str, list[float]] = {}
    for d in diphones:
        levels.setdefault(d.left, []).append(_edge_rms(d, d.start, sr))
        levels.setdefault(d.right, []).append(_edge_rms(d, d.end, sr))
    target = {p: float(np.median(v)) for p, v in levels.items()}
    for d in diphones:
        g = [np.clip(target[p] / _edge_rms(d, at, sr), 0.25, 4.0)
             for p, at in ((d.left, d.start), (d.right, d.end))]
        if is_pause(d.left):
            g[0] = g[1]
        if is_pause(d.right):
            g[1] = g[0]
        ramp = np.interp(np.arange(len(d.audio)), [d.start, d.end], g)
        d.audio = (d.audio * ramp).astype(np.float32)


RecordingLike = Recording | tuple


def _as_recording(i: int, r: RecordingLike) -> Recording:
    if isinstance(r, Recording):
        return r
    audio, sr, transcript, *rest = r
    return Recording(f"recording{i + 1}", np.asarray(audio, np.float32), int(sr), str(transcript),
                     rest[0] if rest else None)


def build_bank(recordings: Sequence[RecordingLike], progress: Callable[[float], None] | None = None,
               cancelled: Callable[[], bool] | None = None, *, name: str = "diphone voice",
               sample_rate: int = BANK_RATE, espeak=None, normalize_pitch: bool = True,
               margin_ms: float = MARGIN_MS) -> DiphoneBank:
    """A diphone bank from recordings: each a `Recording` or (audio, sr, transcript[, words])."""
    from core.speech.diphone.pitch import normalize_pitch as _pitch  # noqa: PLC0415

    recs = [_as_recording(i, r) for i, r in enumerate(recordings)]
    if not recs:
        raise ShowFaceError("no recordings to build a voice from", hint="give at least one recording")
    report = BankReport(recordings=len(recs))
    diphones: list[Diphone] = []
    for i, rec in enumerate(recs):
        if cancelled and cancelled():
            raise ShowFaceError("building the voice was cancelled")
        audio = resample(rec.audio, rec.sample_rate, sample_rate)
        if len(audio) < sample_rate // 10:
            report.failed.append(f"{rec.name}: shorter than 0.1 s")
            continue
        level = np.sqrt(np.mean(audio.astype(np.float64) ** 2)) + 1e-9
        audio = audio * (SPEECH_RMS / level) if level > 1e-5 else audio
        try:
            phonemes = align_recording(audio, sample_rate, rec.transcript, rec.words, espeak)
        except ShowFaceError as exc:
            report.failed.append(f"{rec.name}: {exc.message}")
            continue
        diphones.extend(cut_diphones(audio, sample_rate, phonemes, rec.name, margin_ms))
        if progress:
            progress(0.9 * (i + 1) / len(recs))
    if not diphones:
        raise ShowFaceError("no diphones could be cut from the recordings",
                            hint="; ".join(report.failed) or "check the transcripts")
    normalize_power(diphones, sample_rate)
    if normalize_pitch:
        _pitch(diphones, sample_rate)
    counts = Counter(d.key for d in diphones)
    phonemes = sorted({d.left for d in diphones} | {d.right for d in diphones})
    report.found = dict(sorted(counts.items()))
    report.phonemes = phonemes
    report.missing = [f"{a}-{b}" for a in phonemes for b in phonemes
                      if f"{a}-{b}" not in counts and not (a == PAUSE and b == PAUSE)]
    if progress:
        progress(1.0)
    return DiphoneBank(sample_rate, diphones, name, report)
