"""Sound devices that need no sound card, for running the Player's sound-card clock for real.

- `jack_device(rate)`: a JACK server of the test's own with its `dummy` driver (Debian: jackd2),
  paced by the system clock like a sound card; PortAudio reaches it through its JACK host API
  (Debian's libportaudio2 has it). A JACK server runs at one rate, and calls its clients back
  once a period: 1024 samples (46 ms at 22050 Hz, a sound card's usual buffer) by default. At
  256 (11.6 ms) a pause of the GIL in a big test process (a full garbage collection) can make
  the Python callback miss one now and then on this loaded 2-core machine.
- `alsa_default(text)`: an ALSA configuration (ALSA_CONFIG_PATH: this file only) whose default
  PCM is `text`: `NULL_PCM` is ALSA's `null` device, which needs nothing and is not paced (it
  takes sound as fast as it is given: about 3000x real time here).
Both make PortAudio list devices again (core.sound.refresh_sound) and give the machine's own
devices back afterwards.

Missing pieces skip the tests, naming the package; under CI (CI=true) as root with apt-get, where
.ci/run installs them, they fail instead, so a missing install step cannot pass as a skip.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from core.sound import refresh_sound

NULL_PCM = "pcm.!default { type null }\n"


def missing(what: str, install: str) -> None:
    reason = f"{what} is missing (Debian: apt-get install {install}); the sound-card clock is not run"
    # .ci/run installs it when it runs as root with apt-get: there a missing package is a fault
    if os.environ.get("CI") and os.geteuid() == 0 and shutil.which("apt-get"):
        pytest.fail(reason + " - .ci/run installs it, so CI must have it")
    pytest.skip(reason)


def require_portaudio() -> None:
    try:
        import sounddevice  # noqa: F401 - it loads PortAudio
    except OSError:
        missing("the PortAudio library", "libportaudio2")


def require_jack() -> None:
    require_portaudio()
    if not shutil.which("jackd") or not shutil.which("jack_wait"):
        missing("the JACK server", "jackd2")


@contextmanager
def alsa_default(pcm_text: str):
    folder = Path(tempfile.mkdtemp(prefix="sf-alsa-"))
    conf = folder / "asound.conf"
    conf.write_text(pcm_text, encoding="utf-8")
    saved = os.environ.get("ALSA_CONFIG_PATH")
    os.environ["ALSA_CONFIG_PATH"] = str(conf)
    try:
        ok, why = refresh_sound()
        assert ok, f"PortAudio does not list the test's ALSA device: {why}"
        yield
    finally:
        if saved is None:
            os.environ.pop("ALSA_CONFIG_PATH", None)
        else:
            os.environ["ALSA_CONFIG_PATH"] = saved
        refresh_sound()
        shutil.rmtree(folder, ignore_errors=True)


class JackServer:
    """jackd with the dummy driver, named for this process (others' JACK clients never see it)."""

    def __init__(self, rate: int = 22050, period: int = 1024):
        self.name = f"showface-test-{os.getpid()}-{rate}"
        self.rate = rate
        self.proc = subprocess.Popen(
            ["jackd", "--realtime", "-n", self.name, "-d", "dummy", "-r", str(rate),
             "-p", str(period)],
            env={**os.environ, "JACK_NO_AUDIO_RESERVATION": "1"}, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        ready = subprocess.run(["jack_wait", "-w", "-s", self.name, "-t", "20"],
                               capture_output=True, text=True, timeout=30)
        if ready.returncode != 0 or self.proc.poll() is not None:
            self.close()
            raise AssertionError(f"the test's JACK server did not start: {ready.stdout}")

    def pause(self) -> None:
        """The server stops taking sound (SIGSTOP to the process this test started)."""
        self.proc.send_signal(19)

    def resume(self) -> None:
        self.proc.send_signal(18)

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(18)
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stderr.close()


@contextmanager
def jack_device(rate: int = 22050, period: int = 1024):
    """(the JackServer, PortAudio's index of its output device) while PortAudio sees it."""
    server = JackServer(rate, period)
    saved = os.environ.get("JACK_DEFAULT_SERVER")
    os.environ["JACK_DEFAULT_SERVER"] = server.name
    try:
        ok, why = refresh_sound()
        assert ok, f"PortAudio does not list the test's JACK server: {why}"
        import sounddevice as sd
        jack = next(h for h in sd.query_hostapis() if "JACK" in h["name"])
        yield server, jack["devices"][0]
    finally:
        if saved is None:
            os.environ.pop("JACK_DEFAULT_SERVER", None)
        else:
            os.environ["JACK_DEFAULT_SERVER"] = saved
        refresh_sound()           # PortAudio lets go of the server before it goes
        server.close()


def measure_pacing(sd, device=None, seconds: float = 1.0, rate: int = 22050) -> float:
    """Seconds of sound the device took per second of wall time, after its first callback."""
    taken, first = [0], []

    def callback(outdata, frames, time_info, status):
        outdata.fill(0)
        if not first:
            first.append(time.monotonic())
        else:
            taken[0] += frames

    with sd.OutputStream(device=device, samplerate=rate, channels=1, dtype="float32",
                         callback=callback):
        end = time.monotonic() + 10
        while not first and time.monotonic() < end:
            time.sleep(0.01)
        time.sleep(seconds)
        wall = time.monotonic() - first[0]
        sound = taken[0] / rate
    return sound / wall
