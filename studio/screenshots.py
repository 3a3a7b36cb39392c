"""Retake the README's screenshots of the feature editor and the FTF tester from the real app.

    Xvfb :77 -screen 0 1600x1000x24 &
    DISPLAY=:77 python -m studio.screenshots docs/screenshots

Builds a throw-away project (the bundled demo, plus six IMM model people in neutral and smile
when ../shared/data is there, with the smile FTF learned from them), drives the main window the
way a user would (mouse events on the canvas, the sliders) and captures the X screen with
ImageMagick's `import`. Story docks (studio part 2) are hidden to leave the photos room.
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from core.paths import shared_data
from core.project import store
from core.project.demo import make_demo_project
from core.project.learning import learn_jobs, learning_jobs
from core.project.photos import import_photo
from studio.screenshot_session import capture, open_window, run_steps


def build_project(folder: Path):
    project = make_demo_project(folder)
    imm = shared_data() / "imm_face_db"
    for subject in range(1, 7) if imm.is_dir() else ():
        for state in "12":
            for photo in sorted(imm.glob(f"{subject:02d}-{state}?.jpg"))[:1]:
                entry = import_photo(project, photo, f"imm{subject:02d}")
                project.image_set(f"imm{subject:02d}", create=True).images.append(entry)
    if project.pairs("neutral", "expr:smile"):
        project.ftfs.update(learn_jobs(learning_jobs(project, [("neutral", "expr:smile")])))
    store.save(project)
    return project


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "docs/screenshots").resolve()
    out.mkdir(parents=True, exist_ok=True)
    from PySide6.QtCore import QEvent, QPointF, Qt  # noqa: PLC0415
    from PySide6.QtGui import QMouseEvent  # noqa: PLC0415
    from PySide6.QtWidgets import QApplication, QDockWidget  # noqa: PLC0415

    work = Path(tempfile.mkdtemp(prefix="showface-shots-"))
    build_project(work / "project")
    app, win = open_window(work / "project", work / "settings.ini", (1600, 1000))
    for dock in win.findChildren(QDockWidget):
        if dock not in (win.images_dock, win.undo_dock):
            dock.hide()

    def shot(name: str) -> None:
        capture(app, out / name)

    def click(view, x: float, y: float) -> None:
        at = QPointF(view.mapFromScene(QPointF(x, y)))
        for kind, held in ((QEvent.Type.MouseButtonPress, Qt.MouseButton.LeftButton),
                           (QEvent.Type.MouseButtonRelease, Qt.MouseButton.NoButton)):
            QApplication.sendEvent(view.viewport(), QMouseEvent(
                kind, at, at, Qt.MouseButton.LeftButton, held, Qt.KeyboardModifier.NoModifier))

    def editor() -> None:  # mark the demo's hair line again by hand: five clicks
        ed = win.editor
        win.images_panel.select("demo-base")
        f = win.project.image("demo-base").features
        head = f.lines["Head"].points
        brow = min(f.lines[n].points[:, 1].min() for n in ("LeftBrowTop", "RightBrowTop"))
        x0, x1, top = head[:, 0].min(), head[:, 0].max(), head[:, 1].min()
        ed.canvas.fit()
        ed.canvas.zoom(2.2)
        ed.canvas.centerOn((x0 + x1) / 2, (top + head[:, 1].max()) / 2)
        ed.list.select_name("Hair")
        ed.clear_action.trigger()
        xs = np.linspace(x0 + 0.12 * (x1 - x0), x1 - 0.12 * (x1 - x0), 5)
        u = (xs - xs.mean()) / (xs[-1] - xs.mean())
        for x, y in zip(xs, brow - (0.55 - 0.25 * u ** 2) * (brow - top)):
            click(ed.canvas, x, y)

    def regions() -> None:
        shot("feature_editor.png")
        win.editor.regions_action.setChecked(True)
        win.editor.list.select_name("HighLipTop")

    def tester() -> None:
        shot("feature_regions.png")
        win.editor.regions_action.setChecked(False)
        win.tabs.setCurrentWidget(win.tester)
        t = win.tester
        if "expr:smile" in t.sliders and t.base.findData("imm02-02-1m") >= 0:
            t.base.setCurrentIndex(t.base.findData("imm02-02-1m"))
            t.sliders["expr:smile"].setValue(100)
            t.slicer.force_sync()
            t.result_view.zoom(1.8)
            t.result_view.centerOn(330, 250)

    def mix() -> None:
        shot("ftf_tester.png")
        t = win.tester
        t.reset_amounts()
        t.base.setCurrentIndex(t.base.findData("demo-base"))
        for name, percent in (("expr:surprise", 80), ("viseme:o", 70)):
            if name in t.sliders:
                t.sliders[name].setValue(percent)
        t.slicer.force_sync()
        t.result_view.fit()
        t.result_view.zoom(2.2)
        t.result_view.centerOn(*win.project.image("demo-base").features.lines["Head"].points.mean(axis=0))

    return run_steps(app, win, [editor, regions, tester, mix,
                                lambda: shot("ftf_tester_mix.png")], out, 1200)


if __name__ == "__main__":
    sys.exit(main())
