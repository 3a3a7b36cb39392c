"""The personalized diphone voice (the thesis's audio kernel, §5.2).

text → eSpeak phonemes and their durations → the diphone list → bank lookup (a missing diphone
takes its nearest-class substitute, see classes.py; never silence) → one instance per diphone
chosen by dynamic programming (a join costs nothing between recorded neighbours, else the
spectral mismatch of the two edges) → coupled concatenation (coupling.py). Pauses last as long
as eSpeak says.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.errors import ShowFaceError
from core.speech.audio_io import resample
from core.speech.diphone.align import clean_phonemes, default_espeak
from core.speech.diphone.bank import Diphone, DiphoneBank, cut_diphones
from core.speech.diphone.classes import PAUSE, is_pause, phoneme_distance
from core.speech.diphone.durations import limit_targets, warp
from core.speech.diphone.coupling import (Join, concatenate, join_discontinuity, join_mismatch,
                                          nominal_coupling, search_coupling)
from core.speech.types import Phoneme, Utterance, Word

JOIN_PENALTY = 1.0        # a join between units that were not neighbours
SUBSTITUTE_WEIGHT = 1.5   # per class-distance step of a substituted diphone
MAX_CANDIDATES = 24


@dataclass
class Plan:
    """What synthesis decided: the target diphones, the units used and the substitutions."""

    targets: list[tuple[str, str]]
    units: list[Diphone]
    substituted: dict[int, str]      # target index -> key of the diphone standing in
    from_espeak: list[int]           # targets the bank could not cover at all


def _edge_features(audio: np.ndarray, at: int) -> np.ndarray:
    seg = audio[max(0, at - 128):at + 128].astype(np.float64)
    seg = np.pad(seg, (0, 256 - len(seg))) * np.hanning(256)
    return np.log(np.abs(np.fft.rfft(seg))[2:96:3] + 1e-4)


class DiphoneVoice:
    """Speaks with a diphone bank. `search` is the coupling domain ("fft", "time" or None for
    cuts at the nominal centres); `selection` "best" (dynamic programming) or "typical" (one
    instance per diphone, as a thesis-style bank would hold)."""

    def __init__(self, bank: DiphoneBank, espeak=None, search: str | None = "fft",
                 selection: str = "best", crossfade: int = 32, durations: str = "speaker"):
        if selection not in ("best", "typical"):
            raise ValueError(f"selection must be 'best' or 'typical', not {selection!r}")
        if durations not in ("speaker", "espeak"):
            raise ValueError(f"durations must be 'speaker' or 'espeak', not {durations!r}")
        self.bank, self.search, self.selection, self.crossfade = bank, search, selection, crossfade
        self.durations = durations
        self._espeak = espeak
        self._feats = {id(d): (_edge_features(d.audio, d.start), _edge_features(d.audio, d.end))
                       for d in bank.diphones}
        self.last_joins: dict = {}

    # ---- files --------------------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path, **options) -> "DiphoneVoice":
        return cls(DiphoneBank.load(path), **options)

    def save(self, path: str | Path) -> None:
        self.bank.save(path)

    @property
    def name(self) -> str:
        return self.bank.name

    @property
    def sample_rate(self) -> int:
        return self.bank.sample_rate

    @property
    def espeak(self):
        if self._espeak is None:
            self._espeak = default_espeak()
        return self._espeak

    def __repr__(self) -> str:
        return f"DiphoneVoice({self.name!r}, {len(self.bank.diphones)} diphones)"

    def _feat(self, u: Diphone) -> tuple[np.ndarray, np.ndarray]:
        """Log spectra at the unit's nominal start and end (bank units are precomputed)."""
        f = self._feats.get(id(u))
        return f if f is not None and u.source != "espeak" else (
            _edge_features(u.audio, u.start), _edge_features(u.audio, u.end))

    # ---- choosing units -------------------------------------------------------------------
    def candidates(self, left: str, right: str) -> tuple[list[Diphone], float, str | None]:
        """Instances for a diphone, or those of its nearest-class substitute (with its cost)."""
        exact = self.bank.lookup(left, right)
        if exact:
            return exact, 0.0, None
        best, best_keys = math.inf, []
        for key_left, key_right in self.bank.keys():
            cost = phoneme_distance(left, key_left) + phoneme_distance(right, key_right)
            if cost < best:
                best, best_keys = cost, [(key_left, key_right)]
            elif cost == best and math.isfinite(cost):
                best_keys.append((key_left, key_right))
        if not best_keys:
            return [], math.inf, None
        units = [u for k in best_keys for u in self.bank.lookup(*k)]
        return units, best, f"{best_keys[0][0]}-{best_keys[0][1]}"

    def _typical(self, units: list[Diphone]) -> list[Diphone]:
        if len(units) < 2:
            return units
        f = np.array([np.concatenate(self._feat(u)) for u in units])
        return [units[int(np.argmin(((f - f.mean(0)) ** 2).sum(1)))]]

    def _select(self, lists: list[list[Diphone]], costs: list[float]) -> list[Diphone]:
        """Dynamic programming over the candidate lists: substitution cost plus join costs."""
        lists = [ls[:MAX_CANDIDATES] for ls in lists]
        acc = np.full(len(lists[0]), SUBSTITUTE_WEIGHT * costs[0])
        back = []
        for k in range(1, len(lists)):
            prev, here = lists[k - 1], lists[k]
            ends = np.array([self._feat(u)[1] for u in prev])
            starts = np.array([self._feat(u)[0] for u in here])
            join = np.sqrt(((ends[:, None] - starts[None]) ** 2).mean(2)) + JOIN_PENALTY
            linked = np.array([[v.follows(u) for v in here] for u in prev])
            join[linked] = 0.0
            total = acc[:, None] + join
            back.append(total.argmin(0))
            acc = total.min(0) + SUBSTITUTE_WEIGHT * costs[k]
        pick = [int(acc.argmin())]
        for b in reversed(back):
            pick.append(int(b[pick[-1]]))
        pick.reverse()
        return [lists[k][i] for k, i in enumerate(pick)]

    def plan(self, phonemes: list[Phoneme], render: Utterance | None = None) -> Plan:
        targets = [(a.symbol, b.symbol) for a, b in zip(phonemes, phonemes[1:])
                   if not (is_pause(a.symbol) and is_pause(b.symbol))]
        lists, costs, substituted, from_espeak = [], [], {}, []
        espeak_units = None
        for k, (left, right) in enumerate(targets):
            units, cost, key = self.candidates(left, right)
            if not units:  # nothing in the bank can stand in: take eSpeak's own diphone
                if espeak_units is None:
                    espeak_units = self._espeak_diphones(phonemes, render)
                if k not in espeak_units:
                    raise ShowFaceError(f"the voice {self.name!r} cannot say {left}-{right}",
                                        hint="build it from more recordings")
                units, cost = [espeak_units[k]], 0.0
                from_espeak.append(k)
            elif key:
                substituted[k] = key
            if self.selection == "typical":
                units = self._typical(units)
            lists.append(units)
            costs.append(cost)
        return Plan(targets, self._select(lists, costs), substituted, from_espeak)

    def _espeak_diphones(self, phonemes, render) -> dict[int, Diphone]:
        """eSpeak's own diphones for the targets, by target index, at the bank's level."""
        pad_ms = 50.0   # room for the pauses added around the text
        sr = self.sample_rate
        pad = np.zeros(int(pad_ms * sr / 1000), np.float32)
        audio = np.concatenate([pad, resample(render.audio, render.sample_rate, sr), pad])
        shifted = [Phoneme(p.symbol, p.start_ms + pad_ms, p.end_ms + pad_ms) for p in phonemes]
        shifted[0] = Phoneme(shifted[0].symbol, 0.0, shifted[0].end_ms)
        end_ms = 1000.0 * len(audio) / sr
        shifted[-1] = Phoneme(shifted[-1].symbol, shifted[-1].start_ms, max(end_ms, shifted[-1].end_ms))
        cut = {d.position: d for d in cut_diphones(audio, sr, shifted, source="espeak")}
        level = np.sqrt(np.mean(np.concatenate([d.audio for d in self.bank.diphones]) ** 2))
        for d in cut.values():
            d.audio = (d.audio * level / (np.sqrt(np.mean(d.audio ** 2)) + 1e-9)).astype(np.float32)
        return cut

    # ---- speaking -------------------------------------------------------------------------
    def synthesize(self, text: str, search: str | None | bool = True) -> Utterance:
        """Speech for `text` with its phonemes (and words) timed on the audio."""
        render = self.espeak.synthesize(text)
        phonemes = clean_phonemes(render.phonemes)
        if not phonemes or all(is_pause(p.symbol) for p in phonemes):
            return Utterance(np.zeros(0, np.float32), self.sample_rate, [], [])
        if not is_pause(phonemes[0].symbol):
            phonemes.insert(0, Phoneme(PAUSE, 0.0, 0.0))
        if not is_pause(phonemes[-1].symbol):
            phonemes.append(Phoneme(PAUSE, phonemes[-1].end_ms, phonemes[-1].end_ms))
        if not self.bank.diphones:
            raise ShowFaceError(f"the voice {self.name!r} has no diphones", hint="rebuild it")
        plan = self.plan(phonemes, render)
        domain = self.search if search is True else (search or None)
        joins = [search_coupling(a, b, domain, sample_rate=self.sample_rate) if domain
                 else nominal_coupling(a, b) for a, b in zip(plan.units, plan.units[1:])]
        gaps = self._pause_gaps(phonemes, plan, joins)
        audio, join_pos, bounds = concatenate(plan.units, joins, self.crossfade, gaps)
        self.last_plan = plan
        self.last_joins = {"positions": [p for p, a, b in zip(join_pos, plan.units, plan.units[1:])
                                         if not b.follows(a)], "joins": joins}
        edges = np.maximum.accumulate(np.clip(np.array([0.0, *bounds, len(audio)], float), 0, len(audio)))
        if self.durations == "espeak":
            audio, edges = self._follow_espeak(audio, edges, phonemes)
        return Utterance(audio, self.sample_rate, *self._timing(phonemes, edges, render))

    def _follow_espeak(self, audio, edges, phonemes):
        """Each phoneme time-scaled (WSOLA) to eSpeak's duration for it; the pauses at the two
        ends keep their own length."""
        want = np.diff(edges).copy()
        for i, p in enumerate(phonemes[:len(want)]):
            if 0 < i < len(want) - 1 or not is_pause(p.symbol):
                want[i] = (p.end_ms - p.start_ms) * self.sample_rate / 1000.0
        target = limit_targets(edges, np.concatenate([[0.0], np.cumsum(want)]))
        return warp(audio, self.sample_rate, edges, target), target

    def _pause_gaps(self, phonemes, plan: Plan, joins: list[Join]) -> list[int]:
        """Zeros to add inside a pause that eSpeak holds longer than the two diphone halves."""
        gaps = []
        pauses = {}
        for k, p in enumerate(phonemes[1:-1], 1):
            if is_pause(p.symbol):
                pauses[k] = p.end_ms - p.start_ms
        sr = self.sample_rate
        for k, (a, b, j) in enumerate(zip(plan.units, plan.units[1:], joins)):
            want = pauses.get(k + 1) if is_pause(plan.targets[k][1]) else None
            if want is None:
                gaps.append(0)
                continue
            have = (j.cut_a - a.boundary) + (b.boundary - j.cut_b)
            gaps.append(max(0, int(want * sr / 1000.0) - have))
        return gaps

    def _timing(self, phonemes, edges_samples, render: Utterance):
        """Phonemes and words timed on the output: phoneme k ends at unit k's boundary."""
        edges = list(np.asarray(edges_samples, float) * 1000.0 / self.sample_rate)
        used = phonemes
        out = [Phoneme(p.symbol, float(edges[i]), float(edges[i + 1]), p.stressed)
               for i, p in enumerate(used[:len(edges) - 1])]
        words = []
        for w in render.words:  # a word spans its phonemes, found by eSpeak's own times
            idx = [i for i, p in enumerate(used) if not is_pause(p.symbol)
                   and w.start_ms - 1.0 <= p.start_ms < max(w.end_ms, w.start_ms + 1.0)]
            if idx:
                words.append(Word(w.text, out[idx[0]].start_ms, out[min(idx[-1], len(out) - 1)].end_ms))
        return out, words

    def join_report(self, text: str) -> dict:
        """Discontinuity at the joins of `text` (those between units that were not recorded
        neighbours) with the coupling search and with cuts at the nominal centres."""
        out = {"domain": self.search}
        for label, search in (("with_search", True), ("without_search", None)):
            utt = self.synthesize(text, search=search)
            pairs = [(a, b, j) for a, b, j in zip(self.last_plan.units, self.last_plan.units[1:],
                                                   self.last_joins["joins"]) if not b.follows(a)]
            mism = [join_mismatch(a, b, j, self.sample_rate) for a, b, j in pairs]
            out[label] = {
                **join_discontinuity(utt.audio, self.last_joins["positions"], self.sample_rate),
                "mismatch_wave": float(np.mean([m["wave"] for m in mism])) if mism else 0.0,
                "mismatch_spectral_db": float(np.mean([m["spectral"] for m in mism])) if mism else 0.0}
        return out
