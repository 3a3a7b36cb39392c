"""Snapping a dragged time: to another block's edge when one is near, else to the frame grid."""
from __future__ import annotations

import bisect
import math


def frame_ms(fps: float) -> float:
    return 1000.0 / fps


def to_frame(t_ms: float, fps: float) -> float:
    """The nearest frame instant."""
    return round(t_ms * fps / 1000.0) * 1000.0 / fps


def snap(t_ms: float, fps: float, edges=(), tolerance_ms: float = 0.0, frames: bool = True,
         to_edges: bool = True) -> float:
    """`t_ms` moved to the nearest of `edges` (sorted) within `tolerance_ms`, else to the nearest
    frame when `frames`; never below 0."""
    t_ms = max(0.0, float(t_ms))
    if to_edges and edges and tolerance_ms > 0:
        i = bisect.bisect_left(edges, t_ms)
        near = [edges[k] for k in (i - 1, i) if 0 <= k < len(edges)]
        best = min(near, key=lambda e: abs(e - t_ms))
        if abs(best - t_ms) <= tolerance_ms:
            return float(best)
    return max(0.0, to_frame(t_ms, fps)) if frames else t_ms


def snap_span(start_ms: float, end_ms: float, fps: float, edges=(), tolerance_ms: float = 0.0,
              frames: bool = True, to_edges: bool = True) -> tuple[float, float]:
    """A moved block keeps its length; whichever of its edges lands nearer a snap point wins."""
    length = end_ms - start_ms
    a = snap(start_ms, fps, edges, tolerance_ms, frames, to_edges)
    b = snap(end_ms, fps, edges, tolerance_ms, frames, to_edges) - length
    da, db = abs(a - start_ms), abs(b - start_ms)
    edge_a = to_edges and any(math.isclose(a, e) for e in edges)
    edge_b = to_edges and any(math.isclose(b + length, e) for e in edges)
    if edge_b and (not edge_a or db < da):
        start = b
    else:
        start = a
    start = max(0.0, start)
    return start, start + length
