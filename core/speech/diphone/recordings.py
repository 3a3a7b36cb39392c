"""Reading a folder of a person's recordings for a diphone voice: DIR/NAME.wav, each with its
transcript in DIR/NAME.txt. Used by `showface voice build DIR` and by the studio's Voice panel,
so both refuse the same bad input with the same message (naming the file)."""
from __future__ import annotations

from pathlib import Path

from core.errors import ShowFaceError


def wav_recordings(folder: str | Path) -> list:
    """Every DIR/*.wav with its transcript, as core.speech.diphone.grid.Recording, sorted by
    name. Raises ShowFaceError naming the folder (no wav), or the file (no or empty transcript,
    unreadable audio) before any long work starts."""
    from core.speech.audio_io import read_wav  # noqa: PLC0415
    from core.speech.diphone.grid import Recording  # noqa: PLC0415

    folder = Path(folder)
    if not folder.is_dir():
        raise ShowFaceError("no such folder", file=folder,
                            hint="choose the folder that holds the NAME.wav + NAME.txt recordings")
    wavs = sorted(p for p in folder.iterdir() if p.suffix.lower() == ".wav" and p.is_file())
    if not wavs:
        raise ShowFaceError("no .wav files here", file=folder,
                            hint="put NAME.wav recordings with NAME.txt transcripts in the folder, "
                                 "or use --grid for a GRID-layout folder")
    recs = []
    for wav in wavs:
        txt = wav.with_suffix(".txt")
        if not txt.is_file():
            raise ShowFaceError("this recording has no transcript", file=wav,
                                hint=f"write the words spoken in it to {txt.name}")
        transcript = " ".join(txt.read_text(encoding="utf-8", errors="replace").split())
        if not transcript:
            raise ShowFaceError("the transcript is empty", file=txt, hint="write the words spoken")
        try:
            audio, sr = read_wav(wav)
        except ShowFaceError as exc:
            if exc.file is None:
                raise ShowFaceError(exc.message, file=wav, hint=exc.hint) from None
            raise
        except (OSError, ValueError, EOFError, RuntimeError) as exc:
            # (the wave module raises a bare RuntimeError on a chunk that runs past the end)
            raise ShowFaceError(f"not a readable WAV recording{': ' + str(exc) if str(exc) else ''}",
                                file=wav,
                                hint="save it as PCM or float WAV") from None
        if len(audio) == 0:
            raise ShowFaceError("the recording holds no audio", file=wav,
                                hint="record the sentence again or remove the file")
        recs.append(Recording(wav.stem, audio, sr, transcript))
    return recs
