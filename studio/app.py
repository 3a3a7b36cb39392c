"""`showface-studio [PROJECT]`: start ShowFace Studio.

Without PROJECT it opens the last project, or on the first run the bundled demo (copied into
the user's data folder so it can be edited).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def demo_folder() -> Path:
    from PySide6.QtCore import QStandardPaths  # noqa: PLC0415

    base = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(base or Path.home() / ".showface") / "demo-project"


def open_initial(window, project: str | None) -> None:
    """What to show at start: PROJECT, else the last project, else the demo."""
    from core.errors import ShowFaceError  # noqa: PLC0415
    from core.project.demo import make_demo_project  # noqa: PLC0415

    if project:
        window.open_project(project)
        return
    recent = [p for p in window.recent_projects() if (Path(p) / "project.json").is_file()]
    if recent and window.open_project(recent[0]):
        return
    try:
        make_demo_project(demo_folder())
    except (ShowFaceError, OSError) as exc:
        window.show_error(exc, "Cannot create the demo project")
        return
    window.open_project(demo_folder())
    window.status("first run: the bundled demo project is open")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    parser = argparse.ArgumentParser(prog="showface-studio", description="ShowFace Studio")
    parser.add_argument("project", nargs="?", help="a project folder (with project.json)")
    args, qt_args = parser.parse_known_args(argv[1:])
    from PySide6.QtWidgets import QApplication  # noqa: PLC0415

    from studio.main_window import MainWindow  # noqa: PLC0415

    app = QApplication([argv[0]] + qt_args)
    app.setOrganizationName("ShowFace")
    app.setApplicationName("ShowFace Studio")
    window = MainWindow()
    window.show()
    open_initial(window, args.project)
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
