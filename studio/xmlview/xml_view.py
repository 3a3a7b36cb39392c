"""The XML source of the story, kept in step both ways.

Typing is parsed after a short pause (or at once with Apply): a text that parses replaces the
document's content with one undoable command (the timeline follows); one that does not is
marked at each problem's line, listed below, and the last good timeline stays. A change made
elsewhere (timeline, properties, undo) rewrites the text unless the user is in the middle of an
unparsed edit here (a text that did not parse stays, marked, until Revert or a good Apply); the rewrite keeps the user's comments and layout (core.fml.writer), also
those of a text that changed nothing but them.
"""
from __future__ import annotations

from PySide6.QtCore import QTimer
from PySide6.QtGui import QColor, QFont, QTextCursor, QTextFormat
from PySide6.QtWidgets import (QHBoxLayout, QLabel, QPlainTextEdit, QPushButton, QTextEdit,
                               QVBoxLayout, QWidget)

from core.authoring.commands import ReplaceContent
from core.errors import Problem, ShowFaceError, ValidationError
from core.fml import dumps, parse
from core.fml.source_map import SourceMap
from core.fml.writer import adopt_source
from studio.xmlview.line_numbers import NumberedEditor

PAUSE_MS = 600


class XmlView(QWidget):
    def __init__(self, session, parent=None):
        super().__init__(parent)
        self.session = session
        self.editor = NumberedEditor()
        self.editor.setFont(QFont("Monospace", 9))
        self.editor.setLineWrapMode(QPlainTextEdit.LineWrapMode.NoWrap)
        self.problems: list[Problem] = []
        self.status = QLabel()
        self.status.setWordWrap(True)
        self.apply_button = QPushButton("Apply")
        self.apply_button.clicked.connect(self.apply)
        self.revert_button = QPushButton("Revert")
        self.revert_button.setToolTip("throw away the edits here and show the story's XML")
        self.revert_button.clicked.connect(self.show_document)
        bottom = QHBoxLayout()
        bottom.addWidget(self.status, 1)
        bottom.addWidget(self.revert_button)
        bottom.addWidget(self.apply_button)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.editor)
        layout.addLayout(bottom)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(PAUSE_MS)
        self._timer.timeout.connect(self.apply)
        self._writing = False
        self._applying = False
        self.editor.textChanged.connect(self._typed)
        session.changed.connect(self._document_changed)
        session.document_replaced.connect(self.show_document)
        session.selection_changed.connect(self.show_selection)
        self.selected_line: int | None = None
        self.show_document()

    # ---- document -> text ----------------------------------------------------------------
    def _document_changed(self) -> None:
        if self._applying:
            return          # our own edit: the text is already what the user typed
        if self.problems:   # the user's unfinished text: keep it (Revert shows the story)
            self._mark(self.problems, "The story changed elsewhere meanwhile; Revert shows it "
                                      "(your text here is kept).")
            return
        self.show_document()

    def show_document(self) -> None:
        self.selected_line = None
        text = dumps(self.session.doc)
        if text == self.editor.toPlainText():
            self._mark([])
            return
        cursor = self.editor.textCursor()
        line, col = cursor.blockNumber(), cursor.positionInBlock()
        scroll = self.editor.verticalScrollBar().value()
        self._writing = True
        try:
            self.editor.setPlainText(text)
        finally:
            self._writing = False
        block = self.editor.document().findBlockByNumber(min(line, self.editor.blockCount() - 1))
        cursor = QTextCursor(block)
        cursor.movePosition(QTextCursor.MoveOperation.Right, n=min(col, max(0, block.length() - 1)))
        self.editor.setTextCursor(cursor)
        self.editor.verticalScrollBar().setValue(scroll)
        self._timer.stop()
        self._mark([])

    def show_selection(self, item) -> None:
        """Put the cursor on the selected block's (or group's, or act's) tag in the text."""
        node = getattr(item, "node", None)
        self.selected_line = None
        if node is None or self.problems:
            self._mark(self.problems)
            return
        nodes = list(self.session.doc.walk())
        index = next((k for k, n in enumerate(nodes) if n is node), None)
        if index is None:
            return
        where = SourceMap(self.editor.toPlainText()).element(index + 1)   # +1: the <fml> root
        if where is None:
            return
        self.selected_line = where[0]
        block = self.editor.document().findBlockByNumber(where[0] - 1)
        cursor = QTextCursor(block)
        cursor.movePosition(QTextCursor.MoveOperation.Right, n=where[1] - 1)
        self.editor.setTextCursor(cursor)
        self.editor.centerCursor()
        self._mark([])

    # ---- text -> document -----------------------------------------------------------------
    def _typed(self) -> None:
        if not self._writing:
            self._timer.start()

    def apply(self) -> bool:
        """Parse the text; on success make the document match it (one undoable step)."""
        self._timer.stop()
        text = self.editor.toPlainText()
        try:
            new = parse(text, source="story.fml")
        except ValidationError as exc:
            self._mark(exc.problems)
            return False
        except ShowFaceError as exc:
            self._mark([Problem(exc.message, exc.file, exc.line, exc.col)])
            return False
        doc = self.session.doc
        if new.model == doc.model and new.story == doc.story:
            adopt_source(doc, new)     # comments or layout changed: later rewrites keep them
            self._mark([])
            return True
        self._applying = True
        try:
            ok = self.session.push(ReplaceContent(doc, new, "edit XML"))
        finally:
            self._applying = False
        if not ok:
            self._mark([Problem("the story cannot be played this way (see the status bar)")])
            return False
        self._mark([])
        return True

    def _mark(self, problems: list[Problem], note: str = "") -> None:
        self.problems = list(problems)
        selections = []
        for p in problems:
            if not p.line:
                continue
            block = self.editor.document().findBlockByNumber(p.line - 1)
            if not block.isValid():
                continue
            sel = QTextEdit.ExtraSelection()
            sel.format.setBackground(QColor("#ffd6d6"))
            sel.format.setProperty(QTextFormat.Property.FullWidthSelection, True)
            sel.format.setToolTip(p.message)
            sel.cursor = QTextCursor(block)
            selections.append(sel)
        if not problems and self.selected_line:
            sel = QTextEdit.ExtraSelection()
            sel.format.setBackground(QColor("#e3f2fd"))
            sel.format.setProperty(QTextFormat.Property.FullWidthSelection, True)
            sel.cursor = QTextCursor(self.editor.document().findBlockByNumber(self.selected_line - 1))
            selections.append(sel)
        self.editor.setExtraSelections(selections)
        self.editor.set_bad_lines(p.line for p in problems if p.line)
        if problems:
            lines = [f"line {p.line}: {p.message}" if p.line else p.message for p in problems[:4]]
            self.status.setStyleSheet("color: #b71c1c;")
            self.status.setText("Not applied — the timeline keeps the last good story.\n"
                                + (note + "\n" if note else "") + "\n".join(lines))
        else:
            self.status.setStyleSheet("color: #2e7d32;")
            self.status.setText("In step with the timeline.")

    def error_lines(self) -> list[int]:
        return [p.line for p in self.problems if p.line]
