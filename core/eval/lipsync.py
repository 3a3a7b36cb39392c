"""`showface eval lipsync`: does the animated mouth open and close with the real speaker's?

On a talking-head corpus with word alignments (the GRID layout: video/ID.mpg, align/ID.align):
  1. the speaker's own diphone voice is built from training clips (the test clips held out);
  2. one frame of a training clip, before its speech starts, is the base photo; its features come
     from the face detector; a character bundle is made of it in a temporary folder (core.character)
     with an FTF library (the demo character's by default) and the diphone voice;
  3. each test clip's transcript is rendered as FML, `<talk begin=… duration=…>` at the real
     speech's start and length (so the sentence is placed as in the video), through the real
     pipeline (core.render.export, MP4 with --features-out);
  4. the mouth opening (inner-lip gap, in inter-ocular distances) is measured per frame by the
     same landmark detector on the real frames and on the rendered frames; the animation's own
     feature track is reported too. Pearson correlation at lag 0, and the lag (frames) within
     ±max_lag where the correlation peaks (positive: the animation is late);
  5. the speech: core.speech.mfcc.cepstral_distance of the diphone voice and of eSpeak to the real
     recording of the same sentence.
"""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.eval.mouth import Landmarker, detect_features, opening_from_features, \
    opening_from_landmarks, read_frames
from core.eval.progress import Steps, shown_path
from core.face.features import FaceFeatures
from core.paths import ASSETS

DEFAULT_TEST = ("bgwh9s", "bris3s", "bgau1a")  # as core.speech.diphone.evaluate holds out
MAX_LAG = 8


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3 or a.std() < 1e-12 or b.std() < 1e-12:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def lagged(real: np.ndarray, anim: np.ndarray, max_lag: int = MAX_LAG) -> dict:
    """Correlation of real[t] with anim[t + k] for k in ±max_lag; the peak k is the lag."""
    by = {}
    for k in range(-max_lag, max_lag + 1):
        a, b = (real[:len(real) - k], anim[k:]) if k >= 0 else (real[-k:], anim[:len(anim) + k])
        n = min(len(a), len(b))
        by[k] = correlation(a[:n], b[:n])
    finite = {k: r for k, r in by.items() if np.isfinite(r)}
    lag = max(finite, key=finite.get) if finite else 0
    return {"r0": by[0], "lag": int(lag), "r_at_lag": finite.get(lag, float("nan"))}


def fit_length(x: np.ndarray, n: int) -> np.ndarray:
    """x cut or padded (with its last value, the face at rest) to n frames."""
    x = np.asarray(x, float)
    return x[:n] if len(x) >= n else np.concatenate([x, np.full(n - len(x), x[-1] if len(x) else 0.0)])


def choose_clips(grid_dir: Path, n_test: int, n_train: int | None, test=None) -> tuple[list, list]:
    from core.speech.diphone.grid import grid_ids
    ids = grid_ids(grid_dir)
    if test is None:
        test = [i for i in DEFAULT_TEST if i in ids] or ids[-n_test:]
        test = (test + [i for i in reversed(ids) if i not in test])[:n_test]
    train = [i for i in ids if i not in test]
    if n_train is not None:
        train = train[:n_train]
    if not test or not train:
        raise ShowFaceError(f"need test and training clips; {len(ids)} clips here", file=grid_dir,
                            hint="the voice is built from clips the test leaves out")
    return list(test), train


def _base_frame(grid_dir: Path, clip) -> tuple[np.ndarray, int]:
    """A frame of the clip halfway through the silence before its first word (mouth at rest)."""
    frames, fps = read_frames(grid_dir / "video" / f"{clip.name}.mpg")
    first = clip.words[0].start_ms if clip.words else 0.0
    k = int(np.clip(first * fps / 2000.0, min(5, len(frames) - 1), len(frames) - 1))
    return frames[k], k


def _make_character(folder: Path, image: np.ndarray, features: FaceFeatures, voice,
                    ftf_dir: Path | None) -> None:
    from core.character.bundle import FORMAT
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "base.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    features.image = "base.png"
    features.size = (image.shape[1], image.shape[0])
    features.save(folder / "features.json")
    (folder / "ftf").mkdir(exist_ok=True)
    for f in sorted(Path(ftf_dir).glob("*.json")) if ftf_dir else []:
        shutil.copy(f, folder / "ftf" / f.name)
    voice.save(folder / "voice")
    (folder / "character.json").write_text(json.dumps(
        {"format": FORMAT, "name": "grid speaker", "image": "base.png", "features": "features.json",
         "ftf": "ftf", "voice": "voice"}), encoding="utf-8")


def _story(text: str, begin_ms: float, duration_ms: float) -> str:
    from xml.sax.saxutils import escape
    return (f'<fml><story><act><talk begin="{int(round(begin_ms))}" '
            f'duration="{int(round(duration_ms))}">{escape(text)}</talk></act></story></fml>')


def _track_openings(path: Path) -> np.ndarray:
    rows = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line]
    return np.array([opening_from_features(FaceFeatures.from_dict(
        {"format": "showface.features/1", "lines": r["lines"], "points": r["points"]}))
        for r in rows])


def run_lipsync(grid_dir: str | Path, *, n_test: int = 3, n_train: int | None = None,
                test: list[str] | None = None, ftf_dir: str | Path | None = ASSETS / "demo" / "ftf",
                max_lag: int = MAX_LAG, progress=None, cancelled=None, note=None) -> dict:
    from core.character.bundle import load_character
    from core.render.export import render_to_file
    from core.speech.diphone.align import default_espeak
    from core.speech.diphone.bank import build_bank
    from core.speech.diphone.grid import load_grid_clip
    from core.speech.diphone.voice import DiphoneVoice
    from core.speech.mfcc import cepstral_distance

    grid_dir = Path(grid_dir)
    if not grid_dir.is_dir():
        raise ShowFaceError("not a folder", file=grid_dir,
                            hint="give the GRID speaker folder (video/ID.mpg, align/ID.align)")
    test, train = choose_clips(grid_dir, n_test, n_train, test)
    steps = Steps(len(train) + 2 + 3 * len(test), progress, cancelled, note)
    espeak = default_espeak()
    training = []
    for i in train:
        training.append(load_grid_clip(grid_dir, i))
        steps.step(f"read training clip {i}")
    bank = build_bank(training, name=f"{grid_dir.name} diphones", espeak=espeak)
    voice = DiphoneVoice(bank, espeak=espeak)
    steps.step("diphone voice built")
    meter = Landmarker()
    base_img, base_k = _base_frame(grid_dir, training[0])
    features = detect_features(base_img, meter)
    steps.step("base photo features detected")
    clips, series = [], []
    with tempfile.TemporaryDirectory(prefix="showface-lipsync-") as tmp:
        tmp = Path(tmp)
        _make_character(tmp / "character", base_img, features, voice, ftf_dir)
        character = load_character(tmp / "character")
        for clip_id in test:
            real = load_grid_clip(grid_dir, clip_id)
            frames, fps = read_frames(grid_dir / "video" / f"{clip_id}.mpg")
            real_open = opening_from_landmarks(meter.track(frames))
            steps.step(f"{clip_id}: real mouth measured")
            begin, end = real.words[0].start_ms, real.words[-1].end_ms
            out = tmp / f"{clip_id}.mp4"
            render_to_file(_story(real.transcript, begin, end - begin), character, out,
                           fps=int(round(fps)), size=max(base_img.shape[:2]),
                           features_out=tmp / f"{clip_id}.jsonl", cancelled=cancelled)
            rendered, _ = read_frames(out)
            n = len(frames)
            rend_open = fit_length(opening_from_landmarks(meter.track(rendered)), n)
            track_open = fit_length(_track_openings(tmp / f"{clip_id}.jsonl"), n)
            steps.step(f"{clip_id}: animation rendered and measured")
            d_voice = voice.synthesize(real.transcript)
            e_voice = espeak.synthesize(real.transcript)
            row = {"clip": clip_id, "text": real.transcript, "frames": n,
                   "speech_ms": [begin, end],
                   "rendered": lagged(real_open, rend_open, max_lag),
                   "features": lagged(real_open, track_open, max_lag),
                   "real_mean_opening_iod": float(real_open.mean()),
                   "rendered_mean_opening_iod": float(rend_open.mean()),
                   "cepstral_diphone": cepstral_distance(d_voice.audio, d_voice.sample_rate,
                                                         real.audio, real.sample_rate),
                   "cepstral_espeak": cepstral_distance(e_voice.audio, e_voice.sample_rate,
                                                        real.audio, real.sample_rate)}
            clips.append(row)
            series.append((f"{clip_id}: \"{real.transcript}\"",
                           {"real": real_open, "rendered": rend_open, "animation": track_open}))
            steps.step(f"{clip_id}: speech compared")
    mean = lambda f: float(np.nanmean([f(c) for c in clips]))
    summary = {"correlation": mean(lambda c: c["rendered"]["r0"]),
               "lag_frames": mean(lambda c: c["rendered"]["lag"]),
               "correlation_at_lag": mean(lambda c: c["rendered"]["r_at_lag"]),
               "features_correlation": mean(lambda c: c["features"]["r0"]),
               "features_lag_frames": mean(lambda c: c["features"]["lag"]),
               "cepstral_diphone": mean(lambda c: c["cepstral_diphone"]),
               "cepstral_espeak": mean(lambda c: c["cepstral_espeak"])}
    train_s = float(sum(len(r.audio) / r.sample_rate for r in training))
    results = {"data": shown_path(grid_dir), "test": test, "train": train, "fps": int(round(fps)),
               "max_lag": max_lag, "base": {"clip": train[0], "frame": base_k},
               "ftf_library": shown_path(ftf_dir) if ftf_dir else None,
               "ftf_files": len(list(Path(ftf_dir).glob("*.json"))) if ftf_dir else 0,
               "voice": {"diphones": len(bank.keys()), "train_seconds": train_s,
                         "summary": bank.report.summary()},
               "clips": clips, "summary": summary}
    return {"results": results, "series": series, "base_image": base_img,
            "base_features": features}
