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

import sys
import tempfile
from pathlib import Path

from core.project.demo import make_demo_project
from studio.screenshot_session import capture, open_window, run_steps


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "docs/screenshots").resolve()
    out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="showface-story-shots-"))
    make_demo_project(work / "project")
    app, win = open_window(work / "project", work / "settings.ini")
    panels = win.story
    session = panels.session

    def shot(name: str) -> None:
        capture(app, out / name)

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

    return run_steps(app, win, [select_talk, xml, branch, templates,
                                lambda: shot("templates.png")], out, 1500)


if __name__ == "__main__":
    sys.exit(main())
