"""The properties of the selected block or group, as validated fields.

A field is checked when the user leaves it (core.fml.edits.check_attribute through the
command's constructor, then the session's trial resolve); a bad value turns the field red with
the reason beside it and changes nothing. A good one is one undoable command.
"""
from __future__ import annotations

from PySide6.QtCore import QSize, QTimer
from PySide6.QtWidgets import (QComboBox, QFormLayout, QFrame, QLabel, QLineEdit, QScrollArea,
                               QSizePolicy, QVBoxLayout, QWidget)

from core.authoring.layout import Block, Group, Section
from core.authoring.template_edits import in_step, rename_template, set_parameter
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml import values as v
from core.fml.edits import SetAttribute, SetTalkText

CHOICES = {("expr", "type"): list(v.EXPRESSIONS), ("hdmv", "type"): list(v.HEAD_AXES)}
BAD = "QLineEdit, QComboBox { background: #ffd6d6; }"


class PropertiesPanel(QWidget):
    def __init__(self, session, parent=None):
        super().__init__(parent)
        self.session = session
        self.node = None
        self.title = QLabel("Select a block on the timeline")
        self.title.setWordWrap(True)
        self.form_host = QWidget()
        self.form = QFormLayout(self.form_host)
        self.error = QLabel()
        self.error.setWordWrap(True)
        self.error.setStyleSheet("color: #b71c1c;")
        self.fields: dict[str, QLineEdit | QComboBox] = {}
        # the fields scroll: a selection with many fields must not grow the dock (that moved
        # the timeline under the mouse between a click and a drag)
        content = QWidget()
        inner = QVBoxLayout(content)
        inner.addWidget(self.title)
        inner.addWidget(self.form_host)
        inner.addWidget(self.error)
        inner.addStretch(1)
        self.scroll = QScrollArea()
        self.scroll.setWidgetResizable(True)
        self.scroll.setFrameShape(QFrame.Shape.NoFrame)
        self.scroll.setWidget(content)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.scroll)
        self.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Ignored)
        session.selection_changed.connect(self.show_item)
        # refilled later: the change may come from a field's own editingFinished handler
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self._refresh)
        session.changed.connect(self._timer.start)

    def sizeHint(self) -> QSize:          # the same whatever is selected
        return QSize(280, 220)

    def minimumSizeHint(self) -> QSize:
        return QSize(160, 80)

    def _refresh(self) -> None:
        if self.node is not None and any(n is self.node for n in self.session.doc.walk()):
            self._title(self._placed(self.node))     # the edit may have moved it
            self._fill()
        elif self.node is not None:
            self.show_item(None)

    def _placed(self, node):
        """The block, group or act of `node` in the current layout (None when not laid out)."""
        try:
            lay = self.session.layout()
        except ShowFaceError:
            return None
        # a behaviour is its group (the blocks from its template carry its node too)
        return next((x for x in (*lay.groups, *lay.blocks, *lay.sections) if x.node is node), None)

    def show_item(self, item) -> None:
        self.node = None
        self._title(item)
        self.error.clear()
        self._fill()

    def _title(self, item) -> None:
        if item is None and self.node is not None:
            return                      # not laid out (a branch not shown): keep the old title
        self.node = None
        if isinstance(item, Block):
            self.node = item.node
            where = "" if item.editable else " (from a template: these are the behaviour's)"
            self.title.setText(f"<b>{item.kind}</b> {item.start_ms / 1000:.2f}–{item.end_ms / 1000:.2f} s{where}")
        elif isinstance(item, Section):
            self.node = item.node
            self.title.setText(f"<b>Act {item.act + 1}</b> {item.start_ms / 1000:.2f}–"
                               f"{item.end_ms / 1000:.2f} s: {len(item.node.children)} item(s); "
                               "Delete removes the act")
        elif isinstance(item, Group):
            self.node = item.node
            self.title.setText(f"<b>{item.kind}</b> {item.start_ms / 1000:.2f}–{item.end_ms / 1000:.2f} s")
        elif item is not None and getattr(item, "template", None) is not None:   # TemplatePart
            self.node = item.node
            if isinstance(item.node, m.Template):
                self.title.setText(f"<b>template {item.node.name}</b> (renaming it renames its "
                                   "behaviours)")
            else:
                self.title.setText(f"<b>{item.node.TAG}</b> in template <b>{item.template.name}"
                                   "</b>: values may be {parameters}")
        else:
            self.title.setText("Select a block on the timeline")

    def _fill(self) -> None:
        while self.form.rowCount():
            self.form.removeRow(0)
        self.fields = {}
        node = self.node
        if node is None:
            return
        if isinstance(node, m.Talk):
            self._add("text", node.text)
            try:
                natural = self.session.timing.duration_ms(node.text, node)
                self.form.addRow("spoken", QLabel(f"{natural:.0f} ms as the voice says it; a "
                                                  "duration stretches or squeezes it"))
            except Exception:  # noqa: BLE001 - no voice: no hint
                pass
        names = list(node.ATTRS)
        if isinstance(node, m.Behaviour):
            names += sorted(node.params)
        for name in names:
            value = node.params.get(name) if isinstance(node, m.Behaviour) and name in node.params \
                else getattr(node, name, None)
            self._add(name, value or "")

    def _add(self, name: str, value: str) -> None:
        choices = CHOICES.get((self.node.TAG, name))
        if isinstance(self.node, m.Behaviour) and name == "name":
            choices = list(self.session.doc.model.templates)
        if choices:
            field = QComboBox()
            field.setEditable(True)
            field.addItems(choices)
            field.setCurrentText(value)
            field.lineEdit().editingFinished.connect(lambda n=name: self.commit(n))
            field.activated.connect(lambda _i, n=name: self.commit(n))
        else:
            field = QLineEdit(value)
            field.editingFinished.connect(lambda n=name: self.commit(n))
        field.setObjectName(name)
        self.fields[name] = field
        self.form.addRow(name, field)

    def focus_first(self) -> None:
        """Put the cursor in the first field (the block was double-clicked)."""
        for name in ("text", "val", "type", "name", "repeat", "begin"):
            field = self.fields.get(name)
            if field is not None:
                field.setFocus()
                if isinstance(field, QLineEdit):
                    field.selectAll()
                return

    def value(self, name: str) -> str:
        field = self.fields[name]
        return field.currentText() if isinstance(field, QComboBox) else field.text()

    def set_value(self, name: str, text: str) -> bool:
        """Type `text` into a field and leave it (tests, scripts); True when it was applied."""
        field = self.fields[name]
        if isinstance(field, QComboBox):
            field.setCurrentText(text)
        else:
            field.setText(text)
        return self.commit(name)

    def commit(self, name: str) -> bool:
        node, text = self.node, self.value(name).strip()
        if node is None:
            return False
        current = node.text if name == "text" else (
            node.params.get(name) if isinstance(node, m.Behaviour) and name not in node.ATTRS
            else getattr(node, name, None))
        if text == (current or ""):
            self.fields[name].setStyleSheet("")
            return False
        try:
            if isinstance(node, m.Template) and name == "name":
                command = rename_template(self.session.doc, node, text)
                if command is None:
                    return False
            elif name == "text":
                command = SetTalkText(self.session.doc, node, text)
            elif isinstance(node, m.Behaviour) and name not in node.ATTRS:
                command = set_parameter(self.session.doc, node, name, text or None)
            else:
                command = SetAttribute(self.session.doc, node, name, text or None)
            # in a template: its behaviours get the parameters it now uses, and no others
            command = in_step(self.session.doc, node, command, name, current, text)
            self.session.check(command)
        except ShowFaceError as exc:
            self.fields[name].setStyleSheet(BAD)
            self.error.setText(str(exc))
            return False
        self.fields[name].setStyleSheet("")
        self.error.clear()
        return self.session.push(command)
