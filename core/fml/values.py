"""Reading FML attribute values: clock values, move types and numbers.

Each reader raises ValueError with a message that says what is accepted; the parser adds the
file, line and column.
"""
from __future__ import annotations

import math
import re

# SMIL timecount values (3s, 1.5s, 250ms, 2min, 1h) and clock values (01:02:03.5, 02:03.5);
# a plain number is milliseconds, as in the thesis.
_TIMECOUNT = re.compile(r"^\s*(\d+(?:\.\d*)?|\.\d+)\s*(h|min|s|ms)?\s*$")
_CLOCK = re.compile(r"^\s*(?:(\d+):)?([0-5]?\d):([0-5]?\d(?:\.\d+)?)\s*$")
_UNIT_MS = {None: 1.0, "ms": 1.0, "s": 1000.0, "min": 60000.0, "h": 3600000.0}
CLOCK_HINT = "use milliseconds (1500) or a SMIL clock value (1.5s, 250ms, 2min, 00:01.5)"


def clock_ms(text: str) -> float:
    """A non-negative time in milliseconds from a plain number or a SMIL clock value."""
    m = _TIMECOUNT.match(text)
    if m:
        return float(m.group(1)) * _UNIT_MS[m.group(2)]
    m = _CLOCK.match(text)
    if m:
        hours = float(m.group(1) or 0)
        return ((hours * 60 + float(m.group(2))) * 60 + float(m.group(3))) * 1000.0
    raise ValueError(f"bad time value {text!r}: {CLOCK_HINT}")


def number(text: str, what: str = "value") -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ValueError(f"{what} {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{what} {text!r} is not a finite number")
    return value


# FML expression types (thesis §3.4.1 + disgust, DESIGN.md) and their MPEG-4 FAP 2 numbers
EXPRESSIONS = {"normal": 0, "smile": 1, "sadness": 2, "anger": 3, "fear": 4, "disgust": 5,
               "surprise": 6}
EXPRESSION_ALIASES = {"joy": "smile", "neutral": "normal"}
HEAD_AXES = ("yaw", "pitch", "roll")          # hdmv type 0, 1, 2
RANGE_TYPES = ("left", "right", "up", "down", "yaw", "pitch", "roll")


def expr_type(text: str) -> str:
    name = EXPRESSION_ALIASES.get(text.strip(), text.strip())
    if name not in EXPRESSIONS:
        raise ValueError(f"unknown expression type {text!r}: use one of {', '.join(EXPRESSIONS)}")
    return name


def expr_val(text: str) -> float:
    value = number(text, "expression value")
    if not 0 <= value <= 100:
        raise ValueError(f"expression value {text!r} is outside 0..100 (percent of the expression)")
    return value


def head_axis(text: str) -> str:
    t = text.strip()
    if t in HEAD_AXES:
        return t
    if t in ("0", "1", "2"):
        return HEAD_AXES[int(t)]
    raise ValueError(f"unknown head movement type {text!r}: use yaw, pitch, roll (or 0, 1, 2)")


def head_val(text: str) -> float:
    value = number(text, "head angle")
    if not -180 <= value <= 180:
        raise ValueError(f"head angle {text!r} is outside -180..180 degrees")
    return value


def fap_number(text: str) -> int:
    t = text.strip()
    if not t.isdigit() or not 1 <= int(t) <= 68:
        raise ValueError(f"fap type {text!r} is not an MPEG-4 FAP number 1..68")
    return int(t)


def range_type(text: str) -> str:
    if text.strip() not in RANGE_TYPES:
        raise ValueError(f"unknown range type {text!r}: use one of {', '.join(RANGE_TYPES)}")
    return text.strip()


def repeat_count(text: str) -> float | None:
    """A numeric repeat (negative = loop until told otherwise), or None for an event name."""
    try:
        return number(text, "repeat")
    except ValueError:
        return None


def event_value(text: str | None) -> float | str | None:
    """Event values compare as numbers when they are numbers, else as text."""
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return text.strip()


def same_event_value(a: str | float | None, b: str | float | None) -> bool:
    a = event_value(a) if isinstance(a, str) else a
    b = event_value(b) if isinstance(b, str) else b
    return a is not None and a == b
