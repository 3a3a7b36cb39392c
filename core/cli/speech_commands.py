"""`showface say`: speak a text to a WAV file, with its phoneme and viseme times as JSON.

    showface say "Hello there" -o hello.wav [--voice espeak:en-gb | VOICE_FOLDER]
                 [--phonemes hello.json] [--fps 25] [--rate 175] [--pitch 50]
    showface say --list-voices
"""
from __future__ import annotations

import contextlib
import json
import os
import sys
import wave
from pathlib import Path

import numpy as np

from core.atomic import atomic_path
from core.errors import ShowFaceError

JSON_FORMAT = "showface.speech/1"


def register(sub) -> None:
    p = sub.add_parser("say", help="speak a text to a WAV file, with phoneme and viseme times",
                       description="Speak TEXT with an eSpeak NG voice or a personalized diphone "
                                   "voice; write a 16-bit WAV and, with --phonemes, a JSON list "
                                   "of every phoneme, word and viseme with start and end in ms.")
    p.add_argument("text", nargs="?", help="what to say")
    p.add_argument("-o", "--output", help="the WAV file to write")
    p.add_argument("--voice", default="espeak",
                   help='"espeak", "espeak:en-gb", "en-us+f3" … or a diphone voice folder')
    p.add_argument("--phonemes", metavar="JSON", help="also write phoneme/viseme times here")
    p.add_argument("--fps", type=float, help="add per-frame viseme weights at this frame rate")
    p.add_argument("--rate", type=int, help="eSpeak speed in words a minute (80-450, default 175)")
    p.add_argument("--pitch", type=int, help="eSpeak base pitch 0-99 (default 50)")
    p.add_argument("--list-voices", action="store_true", help="list eSpeak NG's voices and exit")
    p.set_defaults(func=run_say)


def run_say(args) -> int:
    if args.list_voices:
        return _list_voices()
    if not args.text or not args.text.strip():
        raise ShowFaceError("nothing to say", hint='give the text: showface say "Hello" -o hi.wav')
    if not args.output:
        raise ShowFaceError("no output file", hint="give one with -o out.wav")
    for target in filter(None, (args.output, args.phonemes)):
        _check_writable(Path(target))
    if args.fps is not None:
        from core.speech.blocks import frame_rate  # noqa: PLC0415
        frame_rate(args.fps)          # a bad rate fails before anything is written

    from core.speech.voices import load_voice  # noqa: PLC0415 - eSpeak loads on first use
    voice = load_voice(args.voice, rate=args.rate, pitch=args.pitch)
    utt = voice.synthesize(args.text)
    saves = [(Path(args.output), _wav_writer(utt.audio, utt.sample_rate))]
    if args.phonemes:
        doc = speech_json(utt, text=args.text, voice=voice.name, fps=args.fps)
        saves.append((Path(args.phonemes), lambda tmp: tmp.write_text(
            json.dumps(doc, indent=1) + "\n", encoding="utf-8")))
    _save_all(saves)
    # into /dev/stdout or a pipe, the summary must not mix with the sound
    print(f"{args.output}: {utt.duration_ms / 1000:.2f} s, {len(utt.phonemes)} phonemes, "
          f"{len(utt.words)} words ({voice.name})",
          file=sys.stdout if Path(args.output).is_file() else sys.stderr)
    return 0


def _list_voices() -> int:
    from core.speech.espeak import list_variants, list_voices  # noqa: PLC0415
    lines = [f"espeak:{v.name:<18} {v.title:<36} {','.join(v.languages)}" for v in list_voices()]
    lines.append("variants (append as +NAME, e.g. espeak:en-us+f3): " + " ".join(list_variants()))
    lines.append("a diphone voice folder (from `showface voice build`) is a voice too")
    try:
        print("\n".join(lines))
        sys.stdout.flush()
    except BrokenPipeError:   # `showface say --list-voices | head` closed the pipe: not an error
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keeps Python's exit flush quiet
    return 0


def _check_writable(path: Path) -> None:
    if path.is_dir():
        raise ShowFaceError("is a folder, not a file name", file=path, hint="give a file name")
    parent = path.parent if str(path.parent) else Path(".")
    existing = parent
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if existing.exists() and not existing.is_dir():
        raise ShowFaceError(f"cannot write here: {existing} is a file, not a folder", file=path)


def _save_all(saves: list[tuple[Path, object]]) -> None:
    """Write every (path, write(tmp)) to a temporary file; rename them only when all succeeded,
    so a failed save leaves none of them (not a WAV without its phonemes)."""
    current = saves[0][0]
    try:
        with contextlib.ExitStack() as stack:   # atomic_path writes into /dev/stdout or a pipe
            for current, write in saves:
                write(stack.enter_context(atomic_path(current)))
    except OSError as exc:   # a rename failing on the way out names its target as filename2
        where = Path(exc.filename2) if getattr(exc, "filename2", None) else current
        raise ShowFaceError(f"cannot write the file: {exc.strerror or exc}", file=where,
                            hint="choose a folder you can write to") from exc


def _wav_writer(audio: np.ndarray, sample_rate: int):
    pcm = (np.clip(np.asarray(audio, np.float64), -1.0, 1.0) * 32767.0).round().astype("<i2")

    def write(tmp: Path) -> None:
        with wave.open(str(tmp), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(int(sample_rate))
            w.writeframes(pcm.tobytes())
    return write


def write_wav(path: str | Path, audio: np.ndarray, sample_rate: int) -> None:
    """Mono float audio as a 16-bit PCM WAV, written atomically."""
    _save_all([(Path(path), _wav_writer(audio, sample_rate))])


def speech_json(utt, *, text: str, voice: str, fps: float | None = None) -> dict:
    """The JSON `say --phonemes` writes: phonemes, words and viseme segments (both sets), in ms."""
    from core.speech.lipsync import track_for_utterance, viseme_segments  # noqa: PLC0415
    from core.speech.visemes import visemes_for  # noqa: PLC0415

    def ms(x: float) -> float:
        return round(float(x), 3)
    phonemes = []
    for p in utt.phonemes:
        thesis, mpeg4 = visemes_for(p.symbol)
        phonemes.append({"symbol": p.symbol, "start_ms": ms(p.start_ms), "end_ms": ms(p.end_ms),
                         "stressed": p.stressed, "viseme": thesis, "mpeg4_viseme": mpeg4})
    doc = {
        "format": JSON_FORMAT, "text": text, "voice": voice, "sample_rate": utt.sample_rate,
        "duration_ms": ms(utt.duration_ms), "phonemes": phonemes,
        "words": [{"text": w.text, "start_ms": ms(w.start_ms), "end_ms": ms(w.end_ms)}
                  for w in utt.words],
        "visemes": [{"viseme": s.viseme, "start_ms": ms(s.start_ms), "end_ms": ms(s.end_ms)}
                    for s in viseme_segments(utt.phonemes, "thesis")],
        "mpeg4_visemes": [{"viseme": s.viseme, "start_ms": ms(s.start_ms), "end_ms": ms(s.end_ms)}
                          for s in viseme_segments(utt.phonemes, "mpeg4")],
    }
    if fps is not None:
        track = track_for_utterance(utt, fps)
        doc["fps"] = fps
        doc["frames"] = [{k: round(w, 4) for k, w in f.items()} for f in track.frames()]
    return doc


if __name__ == "__main__":  # pragma: no cover
    from core.cli import main
    sys.exit(main(["say", *sys.argv[1:]]))
