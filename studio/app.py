"""`showface-studio [PROJECT]`: start the application."""
from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    from PySide6.QtWidgets import QApplication, QLabel  # noqa: PLC0415

    app = QApplication(argv)
    label = QLabel("ShowFace Studio — under construction")
    label.resize(480, 120)
    label.show()
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
