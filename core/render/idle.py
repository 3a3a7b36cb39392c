"""A natural idle for a face that waits (an `excl` before its event is set): blinks and a
slight, slow head motion, a pure function of time so a held face is never a frozen image and
every frame can still be rendered on its own."""
from __future__ import annotations

import math

BLINK_EVERY_MS = 3700.0
BLINK_MS = 180.0


def blink_amount(t_ms: float) -> float:
    """0 open .. 1 closed: a quick close and open every few seconds, not quite periodic."""
    period = BLINK_EVERY_MS
    n = math.floor(t_ms / period)
    jitter = ((n * 2654435761) % 997) / 997.0 * 0.35 * period  # the next blink comes a bit later
    phase = t_ms - n * period - jitter
    if not (0.0 <= phase < BLINK_MS):
        return 0.0
    return math.sin(math.pi * phase / BLINK_MS)


def idle_motion(t_ms: float) -> tuple[dict[str, float], dict[int, float]]:
    """(head degrees, FAPs) to add while waiting. FAPs 19/20 close the eyelids (IRISD units:
    1024 = the iris diameter, a closed eye)."""
    s = t_ms / 1000.0
    head = {"yaw": 1.8 * math.sin(2 * math.pi * s / 5.3),
            "pitch": 1.0 * math.sin(2 * math.pi * s / 7.1 + 1.0),
            "roll": 0.6 * math.sin(2 * math.pi * s / 9.7 + 2.0)}
    b = 1024.0 * blink_amount(t_ms)
    return head, ({19: b, 20: b} if b else {})
