"""What the README's screenshot scripts (studio.screenshots, studio.story_screenshots) share:
the main window opened on a throw-away project, the X screen captured with ImageMagick's
`import`, and the steps run one after the other with time to draw between them."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def open_window(project: Path, settings: Path, size: tuple[int, int] | None = None):
    """(QApplication, MainWindow) showing `project`; size None fills the screen (Xvfb has no
    window manager to maximise it)."""
    from PySide6.QtCore import QSettings  # noqa: PLC0415
    from PySide6.QtWidgets import QApplication  # noqa: PLC0415

    from studio.main_window import MainWindow  # noqa: PLC0415
    app = QApplication(sys.argv[:1])
    win = MainWindow(QSettings(str(settings), QSettings.Format.IniFormat))
    win.move(0, 0)
    if size is None:
        win.resize(app.primaryScreen().size())
    else:
        win.resize(*size)
    win.show()
    win.open_project(project)
    return app, win


def capture(app, path: Path) -> None:
    app.processEvents()
    subprocess.run(["import", "-window", "root", str(path)], check=True)


def run_steps(app, win, steps, out: Path, gap_ms: int) -> int:
    """Run `steps` (callables) one after the other, `gap_ms` apart, then close the window
    without saving; returns the exit status."""
    from PySide6.QtCore import QTimer  # noqa: PLC0415

    def finish() -> None:
        win.ask_unsaved = lambda: "discard"
        win.close()
        app.quit()
    todo = list(steps) + [finish]

    def run(k: int) -> None:
        todo[k]()
        if k + 1 < len(todo):
            QTimer.singleShot(gap_ms, lambda: run(k + 1))
    QTimer.singleShot(2500, lambda: run(0))
    app.exec()
    print(f"screenshots in {out}")
    return 0
