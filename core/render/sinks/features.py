"""`--features-out`: each frame's target features as one JSON object per line,
{"frame": N, "t_ms": T, "lines": {...}, "points": {...}} in output-image pixels."""
from __future__ import annotations

import json
from pathlib import Path

from core.render.sinks.filesink import AtomicFileSink


class FeaturesJsonlSink(AtomicFileSink):
    needs_rgb = False  # it writes the generator's target features, not pixels

    def __init__(self, path: str | Path, generator):
        super().__init__(path)
        self.generator = generator
        self._fh = None

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        self._fh = open(self._begin(), "w", encoding="utf-8")

    def write(self, frame) -> None:
        d = self.generator.target_features(frame.state).to_dict()
        row = {"frame": frame.index, "t_ms": round(frame.t_ms, 3), "lines": d["lines"],
               "points": d["points"]}
        self._fh.write(json.dumps(row, separators=(",", ":")) + "\n")

    def close(self) -> None:
        self._fh.close()
        self._fh = None
        self._commit()

    def abort(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
        super().abort()
