"""The report's pictures, as PNG: matplotlib figures drawn by its Agg canvas (no pyplot, so no
GUI backend and no global state is touched), and photo strips composed with numpy/OpenCV."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from core.atomic import write_bytes_atomic

COLOURS = {"none": "#999999", "fix": "#1f77b4", "morph": "#ff7f0e", "real": "#2ca02c",
           "animation": "#1f77b4", "rendered": "#9467bd"}
LABELS = {"real": "real video (detector)", "rendered": "rendered video (detector)",
          "animation": "animation's feature track"}


def _figure(rows: int = 1, figsize=(6, 3)):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, 1, squeeze=False)


def _save(fig, path: Path) -> Path:
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    write_bytes_atomic(path, buf.getvalue())
    return path


def per_person_bars(per_person: dict, path: Path, ylabel: str, title: str) -> Path:
    """One panel per state: per person, a bar per generator (per_person[state][gen][person])."""
    states = list(per_person)
    fig, axes = _figure(len(states), (9, 2.4 * len(states)))
    for ax, s in zip(axes[:, 0], states):
        gens = list(per_person[s])
        people = list(per_person[s][gens[0]])
        x = np.arange(len(people))
        w = 0.8 / len(gens)
        for i, g in enumerate(gens):
            ax.bar(x + (i - (len(gens) - 1) / 2) * w, [per_person[s][g][p] for p in people], w,
                   label=g if g != "none" else "untransformed", color=COLOURS.get(g))
        ax.set_xticks(x, people, fontsize=8)
        ax.set_title(s.replace("_", " "), fontsize=10)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=8, ncol=len(gens))
    axes[-1, 0].set_xlabel("IMM person", fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path)


def curves(series: list[tuple[str, dict[str, np.ndarray]]], path: Path, ylabel: str,
           fps: float) -> Path:
    """One panel per clip, one line per named signal (per frame)."""
    fig, axes = _figure(len(series), (9, 2.3 * len(series)))
    for ax, (title, signals) in zip(axes[:, 0], series):
        for name, y in signals.items():
            ax.plot(np.arange(len(y)) / fps, y, label=LABELS.get(name, name), color=COLOURS.get(name),
                    lw=1.4)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def bars(values: dict[str, float], path: Path, ylabel: str, title: str) -> Path:
    fig, axes = _figure(1, (6, 3))
    ax = axes[0, 0]
    ax.bar(list(values), list(values.values()), color="#1f77b4")
    for i, v in enumerate(values.values()):
        ax.text(i, v, f"{v:.1f}", ha="center", va="bottom", fontsize=8)
    ax.set_ylabel(ylabel, fontsize=9)
    ax.set_title(title, fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def _label(tile: np.ndarray, text: str) -> np.ndarray:
    out = np.vstack([np.full((18, tile.shape[1], 3), 255, np.uint8), tile])
    cv2.putText(out, text, (3, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return out


def strip(rows: list[list[tuple[str, np.ndarray]]], path: Path) -> Path:
    """A grid of labelled RGB tiles (each row the same height), saved as PNG."""
    built = []
    for row in rows:
        tiles = [_label(t, name) for name, t in row]
        built.append(np.hstack([np.pad(t, ((2, 2), (2, 2), (0, 0)), constant_values=255)
                                for t in tiles]))
    width = max(r.shape[1] for r in built)
    built = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0)), constant_values=255)
             for r in built]
    ok, png = cv2.imencode(".png", cv2.cvtColor(np.vstack(built), cv2.COLOR_RGB2BGR),
                           [cv2.IMWRITE_PNG_COMPRESSION, 9])
    write_bytes_atomic(path, png.tobytes())
    return path
