"""The Templates dock: the model's templates as a tree, edited without XML.

New / From selection / Rename (or F2 in the tree) / Delete (or the Delete key) work on templates; Add ▾, Delete, ▲ ▼ (Alt+Up/Down) and Parameter…
on their parts; a selected part is edited in the Properties panel like a block (its values may
hold `{param}` placeholders). Place (or dragging a template onto the timeline) puts a behaviour
recalling it into the story. Every action is one undoable core command
(core.authoring.template_edits); the tree is rebuilt after each change, the XML view follows.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from PySide6.QtCore import QMimeData, Qt, QTimer
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (QInputDialog, QLabel, QMenu, QToolButton, QTreeWidget,
                               QTreeWidgetItem, QVBoxLayout, QWidget)

from core.authoring import template_edits as te
from core.authoring.layout import Block, Group, label_of
from core.authoring.palette import KINDS, TITLES
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.templates import placeholders
from studio.flow_layout import flow_widget
from studio.timeline.panel import MIME

NODE_ROLE = Qt.ItemDataRole.UserRole + 1


@dataclass(frozen=True)
class TemplatePart:
    """A selection: a template or a node inside one (what the Properties panel edits)."""
    node: object = field(compare=False)
    template: object = field(compare=False)


class TemplateTree(QTreeWidget):
    """Its template rows can be dragged onto the timeline (as the palette's buttons can)."""

    def mimeTypes(self) -> list[str]:
        return [MIME]

    def mimeData(self, items) -> QMimeData:
        mime = QMimeData()
        node = items[0].data(0, NODE_ROLE) if items else None
        if isinstance(node, m.Template):
            mime.setData(MIME, f"behaviour:{node.name}".encode())
        return mime


class TemplatesPanel(QWidget):
    def __init__(self, session, timeline=None, parent=None):
        super().__init__(parent)
        self.session, self.timeline = session, timeline
        self.tree = TemplateTree()
        self.tree.setHeaderHidden(True)
        self.tree.setDragEnabled(True)
        self.tree.setDragDropMode(QTreeWidget.DragDropMode.DragOnly)
        self.tree.itemSelectionChanged.connect(self._tree_selected)
        self.tree.itemChanged.connect(self._item_renamed)
        self.tree.itemDoubleClicked.connect(self._double_clicked)
        self.info = QLabel()
        self.info.setWordWrap(True)
        self.buttons: dict[str, QToolButton] = {}
        bar_host, bar = flow_widget([])
        for key, text, tip, slot in (
                ("new", "New", "a new, empty template", self.new_template),
                ("from", "From selection", "make a template of the block or group selected on "
                 "the timeline; a behaviour recalling it takes its place", self.from_selection),
                ("rename", "Rename", "rename the template (its behaviours follow)", self.rename),
                ("delete", "Delete", "delete the selected template or part", self.delete),
                ("up", "▲", "move the part earlier", lambda: self.shift(-1)),
                ("down", "▼", "move the part later", lambda: self.shift(1)),
                ("param", "Parameter…", "turn a value of the part into a {parameter} its "
                 "behaviours fill in", self.ask_parameter),
                ("place", "Place", "click on the timeline to put a behaviour recalling the "
                 "template there (or drag the template onto the timeline)", self.place)):
            button = QToolButton()
            button.setText(text)
            button.setToolTip(tip)
            button.clicked.connect(lambda _checked=False, act=slot: act())
            self.buttons[key] = button
            bar.addWidget(button)
        self.add_button = QToolButton()
        self.add_button.setText("Add ▾")
        self.add_button.setToolTip("add a move or a group to the selected part of the template")
        self.add_button.setPopupMode(QToolButton.ToolButtonPopupMode.InstantPopup)
        self.add_menu = QMenu(self)
        for kind in (*KINDS, "seq", "par"):
            self.add_menu.addAction(TITLES.get(kind, kind), lambda k=kind: self.add(k))
        self.add_button.setMenu(self.add_menu)
        bar.addWidget(self.add_button)
        for key, slot in (("Delete", self.delete), ("Alt+Up", lambda: self.shift(-1)),
                          ("Alt+Down", lambda: self.shift(1))):
            action = QAction(key, self)
            action.setShortcut(QKeySequence(key))
            action.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
            action.triggered.connect(lambda _checked=False, act=slot: act())
            self.addAction(action)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(bar_host)
        layout.addWidget(self.tree, 1)
        layout.addWidget(self.info)
        self._filling = False
        self.on_edit = None                   # called with a TemplatePart double-clicked
        self._timer = QTimer(self)            # rebuilt later: the change may come from the tree
        self._timer.setSingleShot(True)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self.refresh)
        session.changed.connect(self._timer.start)
        session.selection_changed.connect(self._selection_changed)
        self.refresh()

    # ---- the tree ------------------------------------------------------------------------
    def refresh(self) -> None:
        selected = self.selected_node()
        self._filling = True
        try:
            self.tree.clear()
            again = None
            for template in self.session.doc.model.of(m.Template):
                top = QTreeWidgetItem([self._template_text(template)])
                top.setData(0, NODE_ROLE, template)
                top.setFlags(top.flags() | Qt.ItemFlag.ItemIsEditable | Qt.ItemFlag.ItemIsDragEnabled)
                self.tree.addTopLevelItem(top)
                again = self._add_parts(top, template, selected) or again
                if template is selected:
                    again = top
            self.tree.expandAll()
            if again is not None:
                again.setSelected(True)
                self.tree.setCurrentItem(again)
        finally:
            self._filling = False
        self._show_info()

    def _template_text(self, template: m.Template) -> str:
        params = sorted(placeholders(template))
        used = len(te.uses(self.session.doc, template.name))
        return f"{template.name}({', '.join(params)})  · used {used}×"

    def _add_parts(self, item: QTreeWidgetItem, node, selected):
        found = None
        for child in node.children:
            text = f"{child.TAG}: {label_of(child)}" if isinstance(child, m.Move) else (
                f"behaviour {child.name}" if isinstance(child, m.Behaviour) else child.TAG)
            sub = QTreeWidgetItem([text])
            sub.setData(0, NODE_ROLE, child)
            sub.setFlags(sub.flags() & ~Qt.ItemFlag.ItemIsDragEnabled)
            item.addChild(sub)
            if child is selected:
                found = sub
            if hasattr(child, "children"):
                found = self._add_parts(sub, child, selected) or found
        return found

    def item_of(self, node) -> QTreeWidgetItem | None:
        """The tree row showing `node` (tests, scripts)."""
        stack = [self.tree.topLevelItem(i) for i in range(self.tree.topLevelItemCount())]
        while stack:
            item = stack.pop()
            if item.data(0, NODE_ROLE) is node:
                return item
            stack.extend(item.child(i) for i in range(item.childCount()))
        return None

    def selected_node(self):
        items = self.tree.selectedItems()
        return items[0].data(0, NODE_ROLE) if items else None

    def selected_template(self) -> m.Template | None:
        node = self.selected_node()
        return te.template_of(self.session.doc, node) if node is not None else None

    def _tree_selected(self) -> None:
        if self._filling:
            return
        node = self.selected_node()
        if node is not None:
            self.session.select(TemplatePart(node, te.template_of(self.session.doc, node)))
        self._show_info()

    def _selection_changed(self, item) -> None:
        if not isinstance(item, TemplatePart) and self.tree.selectedItems():
            self._filling = True
            self.tree.clearSelection()
            self._filling = False
            self._show_info()

    def _show_info(self) -> None:
        template = self.selected_template()
        if template is None:
            self.info.setText("Select a template, or make one: New, or From selection (a block "
                              "on the timeline).")
            return
        params = sorted(placeholders(template))
        used = len(te.uses(self.session.doc, template.name))
        self.info.setText(f"<b>{template.name}</b>: parameters "
                          f"{', '.join('{' + p + '}' for p in params) or 'none'}; recalled by "
                          f"{used} behaviour{'s' if used != 1 else ''}. Edit a part in Properties.")

    def _double_clicked(self, item, _column) -> None:
        node = item.data(0, NODE_ROLE)
        if not isinstance(node, m.Template) and self.on_edit is not None:
            self.on_edit(TemplatePart(node, te.template_of(self.session.doc, node)))

    def _item_renamed(self, item, _column) -> None:
        node = item.data(0, NODE_ROLE)
        if self._filling or not isinstance(node, m.Template):
            return
        name = item.text(0).split("(")[0].strip()
        QTimer.singleShot(0, lambda: self.rename_to(node, name))

    # ---- actions -------------------------------------------------------------------------
    def _push(self, make) -> bool:
        try:
            command = make()
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return False
        return self.session.push(command)

    def _select_later(self, node) -> None:
        """Show the tree after an edit with `node` selected (and in the Properties panel)."""
        self.refresh()
        item = self.item_of(node)
        if item is not None:
            self.tree.setCurrentItem(item)

    def new_template(self, name: str | None = None) -> bool:
        if not self._push(lambda: te.new_template(self.session.doc, name)):
            return False
        self._select_later(self.session.doc.model.of(m.Template)[-1]
                           if name is None else self.session.doc.model.templates[name])
        return True

    def from_selection(self, name: str | None = None) -> bool:
        sel = self.session.selection
        if not isinstance(sel, (Block, Group)):
            self.session.tell("select a block or group on the timeline first")
            return False
        if isinstance(sel, Block) and not sel.editable:
            self.session.tell("this block comes from a template already")
            return False
        name = name or te.free_name(self.session.doc)
        if not self._push(lambda: te.template_from(self.session.doc, sel.node, name)):
            return False
        self._select_later(self.session.doc.model.templates[name])
        return True

    def rename(self) -> None:
        template = self.selected_template()
        if template is None:
            self.session.tell("select a template to rename")
            return
        name, ok = QInputDialog.getText(self, "Rename the template", "New name:", text=template.name)
        if ok:
            self.rename_to(template, name)

    def rename_to(self, template: m.Template, name: str) -> bool:
        try:
            command = te.rename_template(self.session.doc, template, name)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            self.refresh()             # put the old name back in the tree
            return False
        if command is None:
            self.refresh()
            return False
        return self.session.push(command)

    def delete(self) -> bool:
        node = self.selected_node()
        if node is None:
            self.session.tell("select a template or a part of one to delete")
            return False
        if self._push(lambda: te.remove_part(self.session.doc, node)):
            self.session.select(None)
            return True
        return False

    def add(self, kind: str) -> bool:
        node = self.selected_node()
        if node is None:
            self.session.tell("select a template (or a part of one) to add to")
            return False
        doc = self.session.doc
        if isinstance(node, (m.Template, m.Seq, m.Par)):
            holder, index = node, None
        else:                          # after the selected move, in its container
            holder = doc.parent_of(node)
            index = next(i for i, c in enumerate(holder.children) if c is node) + 1
        if not self._push(lambda: te.add_part(doc, holder, kind, index)):
            return False
        added = holder.children[index if index is not None else -1]
        self._select_later(added)
        return True

    def shift(self, step: int) -> bool:
        node = self.selected_node()
        if node is None:
            return False
        ok = self._push(lambda: te.shift_part(self.session.doc, node, step))
        if ok:
            self._select_later(node)
        return ok

    def ask_parameter(self) -> None:
        node = self.selected_node()
        if node is None or isinstance(node, m.Template):
            self.session.tell("select a part of a template (a talk, an expression…)")
            return
        names = (["text"] if isinstance(node, m.Talk) else []) + [
            a for a in node.ATTRS if getattr(node, a, None) is not None and a != "ev_val"]
        if not names:
            self.session.tell(f"this <{node.TAG}> has no value to make a parameter of")
            return
        attr, ok = QInputDialog.getItem(self, "Make a parameter", "Value:", names, 0, False)
        if not ok:
            return
        param, ok = QInputDialog.getText(self, "Make a parameter", "Parameter name:", text=attr)
        if ok:
            self.make_parameter(attr, param)

    def make_parameter(self, attr: str, param: str) -> bool:
        node = self.selected_node()
        ok = self._push(lambda: te.make_parameter(self.session.doc, node, attr, param.strip()))
        if ok:
            self._select_later(node)
        return ok

    def place(self) -> bool:
        template = self.selected_template()
        if template is None or self.timeline is None:
            self.session.tell("select the template to place")
            return False
        self.timeline.arm(("behaviour", template.name))
        return True
