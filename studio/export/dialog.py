"""Export the open story: MP4 (H.264 + AAC), WAV, a PNG sequence (a folder), MPEG-4 .fap, FML.

The render runs on the main window's TaskRunner (studio.export.render: core's render path with
progress and cancel, on the session's speech cache) on a snapshot of the document — a worker never reads the live one while
the user edits it — with the events set so far in the preview.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (QComboBox, QDialog, QFileDialog, QFormLayout, QHBoxLayout, QLabel,
                               QDoubleSpinBox, QLineEdit, QProgressBar, QPushButton, QSpinBox,
                               QVBoxLayout)

from core.errors import ShowFaceError
from core.fml import dumps, save
from studio.export.render import export_story

FORMATS = {"MP4 video": ".mp4", "WAV sound": ".wav", "PNG sequence (folder)": "",
           "MPEG-4 FAP (.fap)": ".fap", "FML story": ".fml"}


class ExportDialog(QDialog):
    finished_export = Signal(object)    # ExportResult or the FML path
    failed_export = Signal(str)

    def __init__(self, session, runner, parent=None):
        super().__init__(parent)
        self.setWindowTitle("Export the story")
        self.session, self.runner = session, runner
        self.task_id: int | None = None
        self.outcome = None
        self.error: str | None = None
        self.format = QComboBox()
        self.format.addItems(list(FORMATS))
        self.format.currentTextChanged.connect(self._format_changed)
        self.path = QLineEdit()
        browse = QPushButton("Browse…")
        browse.clicked.connect(self._browse)
        where = QHBoxLayout()
        where.addWidget(self.path, 1)
        where.addWidget(browse)
        self.size = QSpinBox()
        self.size.setRange(64, 2048)
        self.size.setSingleStep(64)
        self.size.setValue(512)
        self.size.setSuffix(" px")
        self.fps = QDoubleSpinBox()  # NTSC rates (23.976, 29.97, 59.94) are fractional
        self.fps.setDecimals(3)
        self.fps.setRange(1, 120)
        self.fps.setValue(float(session.fps))
        self.fps.setSuffix(" fps")
        self.progress = QProgressBar()
        self.progress.setRange(0, 1000)
        self.message = QLabel()
        self.message.setWordWrap(True)
        self.export_button = QPushButton("Export")
        self.export_button.clicked.connect(self.start)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(self.cancel)
        form = QFormLayout()
        form.addRow("Format", self.format)
        form.addRow("File", where)
        form.addRow("Size", self.size)
        form.addRow("Frame rate", self.fps)
        buttons = QHBoxLayout()
        buttons.addStretch(1)
        buttons.addWidget(self.cancel_button)
        buttons.addWidget(self.export_button)
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.progress)
        layout.addWidget(self.message)
        layout.addLayout(buttons)
        runner.progressed.connect(self._progressed)
        self._format_changed(self.format.currentText())

    def _default_path(self, suffix: str) -> str:
        base = self.session.path.with_suffix("") if self.session.path else Path.home() / "story"
        return str(base) + ("-frames" if suffix == "" else suffix)

    def _format_changed(self, name: str) -> None:
        suffix = FORMATS[name]
        current = self.path.text()
        self.path.setText(str(Path(current).with_suffix(suffix)) if current and suffix
                          else self._default_path(suffix))
        for w in (self.size, self.fps):
            w.setEnabled(suffix not in (".fml", ".wav") or (w is self.fps and suffix == ".wav"))

    def _browse(self) -> None:
        suffix = FORMATS[self.format.currentText()]
        if suffix == "":
            chosen = QFileDialog.getExistingDirectory(self, "Folder for the PNG frames")
        else:
            chosen, _ = QFileDialog.getSaveFileName(self, "Export to", self.path.text(), f"*{suffix}")
        if chosen:
            self.path.setText(chosen)

    def choose(self, format_name: str, path: str | Path, size: int | None = None,
               fps: float | None = None) -> None:
        """Fill the form (tests, scripts)."""
        self.format.setCurrentText(format_name)
        self.path.setText(str(path))
        if size:
            self.size.setValue(size)
        if fps:
            self.fps.setValue(fps)

    @property
    def busy(self) -> bool:
        return self.task_id is not None

    def start(self) -> None:
        suffix = FORMATS[self.format.currentText()]
        out = self.path.text().strip()
        if not out:
            self._fail("choose where to export to")
            return
        self.outcome, self.error = None, None
        if suffix == ".fml":
            try:
                save(self.session.doc, out)
            except (ShowFaceError, OSError) as exc:
                self._fail(str(exc))
                return
            self._done(Path(out))
            return
        self.progress.setValue(0)
        self.message.setText("Rendering…")
        self.export_button.setEnabled(False)
        self.task_id = self.runner.run(
            f"Export {Path(out).name}", export_story, dumps(self.session.doc),
            self.session.character, out, fps=self.fps.value(), size=self.size.value(),
            events=list(self.session.events), utterances=self.session.utterances,
            on_done=self._done, on_error=self._fail)
        self.cancel_button.setText("Cancel")

    def cancel(self) -> None:
        if self.task_id is not None:
            self.runner.cancel(self.task_id)
            self.task_id = None
            self.export_button.setEnabled(True)
            self.message.setText("Cancelled; nothing was written.")
            self.cancel_button.setText("Close")
            self.failed_export.emit("cancelled")
        else:
            self.reject()

    def _progressed(self, task_id: int, fraction: float) -> None:
        if task_id == self.task_id:
            self.progress.setValue(int(fraction * 1000))

    def _done(self, result) -> None:
        self.task_id = None
        self.outcome = result
        self.export_button.setEnabled(True)
        self.progress.setValue(1000)
        self.cancel_button.setText("Close")     # nothing left to cancel
        frames = getattr(result, "frames", None)
        where = getattr(result, "path", result)
        self.message.setText(f"Written {where}" + (f" ({frames} frames)" if frames else ""))
        self.finished_export.emit(result)

    def _fail(self, text: str) -> None:
        self.task_id = None
        self.error = text
        self.cancel_button.setText("Close")
        self.export_button.setEnabled(True)
        self.message.setText(text)
        self.failed_export.emit(text)
