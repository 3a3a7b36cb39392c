"""Retake the README's screenshots of the story docks (timeline, FML source, preview) from the
real app, at a common 1920×1080 screen.

    Xvfb :78 -screen 0 1920x1080x24 &
    DISPLAY=:78 python -m studio.story_screenshots docs/screenshots

Opens a throw-away copy of the bundled demo project, fits the timeline, selects the talk "I am
ShowFace…" with the playhead in it (timeline.png), shows the FML source in step with that
selection (timeline-xml.png), then sets the event mood = 0 and stills the preview inside the
branch it takes (preview.png), then opens the Templates dock on the demo's greeting template
(templates.png). Captures the X screen with ImageMagick's `import`.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from core.project.demo import make_demo_project


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "docs/screenshots").resolve()
    out.mkdir(parents=True, exist_ok=True)
    from PySide6.QtCore import QSettings, QTimer  # noqa: PLC0415
    from PySide6.QtWidgets import QApplication  # noqa: PLC0415

    from studio.main_window import MainWindow  # noqa: PLC0415

    work = Path(tempfile.mkdtemp(prefix="showface-story-shots-"))
    make_demo_project(work / "project")
    app = QApplication(sys.argv[:1])
    win = MainWindow(QSettings(str(work / "settings.ini"), QSettings.Format.IniFormat))
    win.move(0, 0)
    win.resize(app.primaryScreen().size())     # Xvfb has no window manager to maximise it
    win.show()
    win.open_project(work / "project")
    panels = win.story
    session = panels.session

    def shot(name: str) -> None:
        app.processEvents()
        subprocess.run(["import", "-window", "root", str(out / name)], check=True)

    def select_talk() -> None:
        panels.timeline.fit()
        talk = next(b for b in session.layout().blocks if "ShowFace" in b.label)
        session.select(talk)
        session.set_time(2400.0)
        panels.preview.slicer.force_sync()

    def xml() -> None:
        shot("timeline.png")
        panels.xml_dock.show()
        panels.xml_dock.raise_()

    def branch() -> None:
        shot("timeline-xml.png")
        panels.properties_dock.raise_()
        session.select(None)
        session.set_event("mood", "0", 0.0)
        session.set_time(5200.0)
        panels.preview.slicer.force_sync()

    def templates() -> None:
        shot("preview.png")
        panels.templates_dock.show()
        panels.templates_dock.raise_()
        panels.templates.tree.expandAll()
        top = panels.templates.tree.topLevelItem(0)
        if top is not None and top.childCount():
            panels.templates.tree.setCurrentItem(top.child(0))

    def finish() -> None:
        shot("templates.png")
        win.ask_unsaved = lambda: "discard"
        win.close()
        app.quit()

    steps = [select_talk, xml, branch, templates, finish]

    def run(k: int) -> None:  # one after the other, each with time to draw
        steps[k]()
        if k + 1 < len(steps):
            QTimer.singleShot(1500, lambda: run(k + 1))
    QTimer.singleShot(2500, lambda: run(0))
    app.exec()
    print(f"screenshots in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
