"""The frame clock at an exact frame rate (a Fraction from core.speech.blocks.frame_rate:
25 is 25/1, 29.97 is NTSC's 30000/1001). Frame i starts at i·den·1000/num ms, never at a sum of
rounded frame lengths; at a whole rate every value is the same float as i·1000/fps."""
from __future__ import annotations

import math
from fractions import Fraction

from core.speech.blocks import frame_rate

__all__ = ["frame_rate", "plain_fps", "frame_time_ms", "frame_at_ms", "frames_in_ms"]


def plain_fps(rate: Fraction) -> int | float:
    """The rate for people and JSON: 25 stays the int 25, 30000/1001 is 29.97002997..."""
    return rate.numerator if rate.denominator == 1 else float(rate)


def frame_time_ms(index: int, rate: Fraction) -> float:
    """When frame `index` starts: index·den·1000/num ms, one correctly rounded division (the
    same float as index·1000/fps for a whole rate)."""
    return index * 1000 * rate.denominator / rate.numerator


def frame_at_ms(t_ms: float, rate: Fraction) -> int:
    """The frame that shows time t (a nanosecond of float noise does not go back a frame)."""
    return int(math.floor(t_ms * rate.numerator / (1000.0 * rate.denominator) + 1e-9))


def frames_in_ms(t_ms: float, rate: Fraction) -> float:
    """t in frames, as a float (t·num / (1000·den))."""
    return t_ms * rate.numerator / (1000.0 * rate.denominator)
