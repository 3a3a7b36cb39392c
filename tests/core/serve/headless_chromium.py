"""Headless Chromium driven over the Chrome DevTools protocol, for the page tests.

Started in its own process group with every background service off and a host-resolver rule
that lets it reach 127.0.0.1 only; `close()` ends the whole group. The protocol needs only a
WebSocket client (websockets' sync one): navigate, wait for the load, evaluate a script.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
import urllib.request
from pathlib import Path

from websockets.sync.client import connect

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--no-pings", "--mute-audio",
         "--disable-domain-reliability",
         # an AudioContext runs without a click (else it stays "suspended"), on Chromium's fake
         # output (real-time clock, no sound card needed, the same on every machine)
         "--autoplay-policy=no-user-gesture-required", "--disable-audio-output",
         "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
         "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0"]


class Chromium:
    def __init__(self, profile: Path, timeout: float = 30.0):
        self.profile = Path(profile)
        self.log = self.profile.parent / "chromium.log"
        self._ids = 0
        self.events: list[dict] = []
        with open(self.log, "wb") as log:
            self.proc = subprocess.Popen([str(CHROMIUM), *FLAGS, f"--user-data-dir={self.profile}",
                                          "about:blank"], stdin=subprocess.DEVNULL,
                                         stdout=log, stderr=log, start_new_session=True)
        try:
            port = self._devtools_port(timeout)
            self._socket = connect(self._page_socket(port, timeout), max_size=None,
                                   open_timeout=timeout)
            self.ws = self._socket.__enter__()
        except BaseException:
            self._kill()
            raise

    def _devtools_port(self, timeout: float) -> int:
        marker = self.profile / "DevToolsActivePort"
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise RuntimeError(f"chromium exited ({self.proc.returncode}); see {self.log}")
            if marker.is_file() and marker.read_text().strip():
                return int(marker.read_text().split()[0])
            time.sleep(0.05)
        raise RuntimeError(f"chromium did not open its DevTools port; see {self.log}")

    def _page_socket(self, port: int, timeout: float) -> str:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=timeout) as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
            time.sleep(0.05)
        raise RuntimeError("chromium has no page target")

    def call(self, method: str, timeout: float = 60.0, **params) -> dict:
        self._ids += 1
        rid = self._ids
        self.ws.send(json.dumps({"id": rid, "method": method, "params": params}))
        end = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.01, end - time.monotonic())))
            if msg.get("id") == rid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_event(self, method: str, timeout: float = 30.0) -> dict:
        for i, msg in enumerate(self.events):
            if msg.get("method") == method:
                return self.events.pop(i)
        end = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.01, end - time.monotonic())))
            if msg.get("method") == method:
                return msg
            self.events.append(msg)

    def open(self, url: str) -> None:
        self.call("Page.enable")
        self.call("Runtime.enable")
        self.call("Log.enable")            # CSP violations, failed loads
        self.call("Page.navigate", url=url)
        self.wait_event("Page.loadEventFired")

    def evaluate(self, expression: str, timeout: float = 60.0):
        """The value of a JavaScript expression (a Promise is awaited); page errors raise."""
        result = self.call("Runtime.evaluate", timeout=timeout, expression=expression,
                           awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise RuntimeError(f"page script failed: {text}")
        return result["result"].get("value")

    def console_errors(self) -> list[str]:
        """console.error calls and the browser's own errors (a CSP violation, a failed load)."""
        errors = []
        for m in self.events:
            if m.get("method") == "Runtime.consoleAPICalled" and m["params"].get("type") == "error":
                errors.append(" ".join(str(a.get("value", a.get("description", "")))
                                       for a in m["params"]["args"]))
            elif m.get("method") == "Log.entryAdded" and m["params"]["entry"].get("level") == "error":
                entry = m["params"]["entry"]
                errors.append(f"{entry.get('text', '')} {entry.get('url', '')}".strip())
        return errors

    def close(self) -> None:
        try:
            self.call("Browser.close", timeout=10)
        except Exception:  # noqa: BLE001 - it may already be gone; the group is ended below
            pass
        try:
            self._socket.__exit__(None, None, None)
        finally:
            self._kill()

    def _kill(self) -> None:
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(self.proc.pid, sig)      # the group this test started, by its id
            except ProcessLookupError:
                break
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                continue
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
