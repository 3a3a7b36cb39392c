"""Model image sets: a model person's photos, each tagged with its state; import, tag, learn.

Selecting a photo opens it in the feature editor. Learning runs on the task runner and adds
the FTFs with one undoable command each.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (QComboBox, QFileDialog, QHBoxLayout, QInputDialog, QLabel, QPushButton,
                               QTreeWidget, QTreeWidgetItem, QVBoxLayout, QWidget)

from core.errors import ShowFaceError
from core.face.features import LINE_NAMES, POINT_NAMES
from core.project.characters import export_character
from core.project.commands import AddCharacter, AddImage, PutFtf, RemoveImage, SetState
from core.project.learning import default_transitions, learn_jobs, learning_jobs
from core.project.photos import PHOTO_SUFFIXES, import_photo
from core.project.states import SUGGESTED_STATES
from studio.editor import marking_ops
from studio.flow_layout import flow_widget

TOTAL = len(LINE_NAMES) + len(POINT_NAMES)


class ImageSetsPanel(QWidget):
    image_selected = Signal(str)

    def __init__(self, window, parent=None):
        super().__init__(parent)
        self.window_ = window
        self.tree = QTreeWidget()
        self.tree.setHeaderLabels(["photo", "state", "marked"])
        self.tree.setColumnWidth(0, 140)
        self.tree.setColumnWidth(1, 90)
        self.state = QComboBox()
        self.state.setEditable(True)
        self.state.addItems(SUGGESTED_STATES)
        self.state.setToolTip("the state this photo shows; type your own (viseme:NAME, expr:NAME)")
        self.tag_button = QPushButton("Tag")
        self.import_button = QPushButton("Import photos…")
        self.remove_button = QPushButton("Remove")
        self.character_button = QPushButton("Make character…")
        self.character_button.setToolTip("a character folder (photo, features, the FTF library) "
                                         "from the selected photo, for the player and render")
        self.characters_label = QLabel()
        self.characters_label.setWordWrap(True)
        self.learn_button = QPushButton("Learn FTFs")
        self.learn_button.setToolTip("learn an FTF from the 'from' state to every other tagged state")
        self.learn_from = QComboBox()
        self.learn_from.setToolTip("the source state of the FTFs to learn")
        row = QHBoxLayout()
        row.addWidget(self.state, 1)
        row.addWidget(self.tag_button)
        # the buttons wrap in a narrow dock (the window must fit a 1366 px screen)
        buttons_host, _flow = flow_widget([self.import_button, self.remove_button,
                                           self.character_button])
        self.state.setMinimumContentsLength(6)
        self.learn_from.setMinimumContentsLength(6)
        for combo in (self.state, self.learn_from):
            combo.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToMinimumContentsLengthWithIcon)
        learn_row = QHBoxLayout()
        learn_row.addWidget(QLabel("from"))
        learn_row.addWidget(self.learn_from, 1)
        learn_row.addWidget(self.learn_button)
        layout = QVBoxLayout(self)
        layout.addWidget(self.tree, 1)
        layout.addLayout(row)
        layout.addWidget(buttons_host)
        layout.addLayout(learn_row)
        layout.addWidget(self.characters_label)
        self.tree.currentItemChanged.connect(self._current_changed)
        self.tag_button.clicked.connect(lambda: self.tag(self.state.currentText()))
        self.import_button.clicked.connect(self.ask_import)
        self.remove_button.clicked.connect(self.remove_current)
        self.learn_button.clicked.connect(self._learn_clicked)
        self.character_button.clicked.connect(self.ask_character)

    @property
    def project(self):
        return self.window_.project

    # --- the tree ---------------------------------------------------------------------------
    def refresh(self, *_args) -> None:
        current = self.current_id()
        self.tree.blockSignals(True)  # a refresh must not echo back as a selection
        self.tree.clear()
        for s in self.project.image_sets:
            top = QTreeWidgetItem([s.name, "", f"{len(s.images)} photos"])
            top.setFlags(top.flags() & ~Qt.ItemFlag.ItemIsSelectable)
            self.tree.addTopLevelItem(top)
            for im in s.images:
                marked = f"{len(im.done())}/{TOTAL}" + (" ⚠" if im.problem else "")
                item = QTreeWidgetItem([Path(im.image).name, im.state, marked])
                item.setData(0, Qt.ItemDataRole.UserRole, im.id)
                if im.problem:
                    item.setToolTip(0, im.problem)
                top.addChild(item)
                if im.id == current:
                    self.tree.setCurrentItem(item)
            top.setExpanded(True)
        self.tree.blockSignals(False)
        self._fill_learn_from()
        self.refresh_characters()

    def _fill_learn_from(self) -> None:
        current = self.learn_from.currentText() or "neutral"
        self.learn_from.clear()
        self.learn_from.addItems(self.project.states() or ["neutral"])
        self.learn_from.setCurrentText(current if current in self.project.states() else "neutral")

    def _learn_clicked(self) -> None:
        src = self.learn_from.currentText() or "neutral"
        self.learn([(src, s) for s in self.project.states() if s != src and self.project.pairs(src, s)])

    def update_marked(self, image_id: str, _name: str = "") -> None:
        item = self._item(image_id)
        if item is not None:
            im = self.project.image(image_id)
            item.setText(2, f"{len(im.done())}/{TOTAL}" + (" ⚠" if im.problem else ""))

    def _item(self, image_id: str) -> QTreeWidgetItem | None:
        for i in range(self.tree.topLevelItemCount()):
            top = self.tree.topLevelItem(i)
            for j in range(top.childCount()):
                if top.child(j).data(0, Qt.ItemDataRole.UserRole) == image_id:
                    return top.child(j)
        return None

    def current_id(self) -> str | None:
        item = self.tree.currentItem()
        return None if item is None else item.data(0, Qt.ItemDataRole.UserRole)

    def step(self, delta: int) -> None:
        """Select the next (or previous) photo of the project."""
        ids = [im.id for im in self.project.images()]
        if not ids:
            return
        current = self.current_id()
        index = (ids.index(current) + delta) % len(ids) if current in ids else 0
        self.select(ids[index])

    def select(self, image_id: str) -> None:
        item = self._item(image_id)
        if item is not None:
            self.tree.setCurrentItem(item)

    def _current_changed(self, *_args) -> None:
        image_id = self.current_id()
        if image_id is not None:
            self.state.setCurrentText(self.project.image(image_id).state)
            self.image_selected.emit(image_id)

    # --- actions ------------------------------------------------------------------------------
    def ask_import(self) -> None:
        files, _ = QFileDialog.getOpenFileNames(
            self, "Import model photos", "", "Photos (" + " ".join(f"*{s}" for s in PHOTO_SUFFIXES) + ")")
        if not files:
            return
        default = self.project.image_sets[-1].name if self.project.image_sets else "model1"
        name, ok = QInputDialog.getText(self, "Image set", "Model person (image set):", text=default)
        if ok and name.strip():
            self.import_photos(files, name.strip())

    def import_photos(self, files, set_name: str) -> list[str]:
        """Import photos (IMM .jpg with .asf beside come with their landmarks); their ids."""
        ids = []
        stack = self.window_.undo_stack
        stack.beginMacro(f"import {len(files)} photo(s)")
        try:
            for path in files:
                try:
                    entry = import_photo(self.project, path, set_name)
                except ShowFaceError as exc:
                    self.window_.show_error(exc)
                    continue
                self.window_.push(AddImage(self.project, set_name, entry))
                ids.append(entry.id)
        finally:
            stack.endMacro()
        self.window_.status(f"imported {len(ids)} photo(s) into {set_name}")
        if self.window_.auto_guess and marking_ops.available("detect"):
            for image_id in ids:  # a new photo starts from the automatic guess
                if not self.project.image(image_id).features.lines:
                    self.window_.editor.detect(image_id)
        if ids:
            self.select(ids[0])
        return ids

    def tag(self, state: str) -> None:
        image_id = self.current_id()
        if image_id is None:
            return
        try:
            self.window_.push(SetState(self.project, image_id, state))
        except ShowFaceError as exc:
            self.window_.show_error(exc)

    def remove_current(self) -> None:
        image_id = self.current_id()
        if image_id is not None:
            self.window_.push(RemoveImage(self.project, image_id))

    def refresh_characters(self, *_args) -> None:
        names = [c.name for c in self.project.characters]
        self.characters_label.setText("Characters: " + (", ".join(names) if names else "none yet"))

    def ask_character(self) -> None:
        image_id = self.current_id()
        if image_id is None:
            self.window_.status("select a marked photo first")
            return
        name, ok = QInputDialog.getText(self, "Make character", "Character name:", text=image_id)
        if ok and name.strip():
            self.make_character(image_id, name.strip())

    def make_character(self, image_id: str, name: str):
        """Write the character folder and list it in the project (undoable); its reference."""
        try:
            ref = export_character(self.project, image_id, name)
        except (ShowFaceError, OSError) as exc:
            self.window_.show_error(exc)
            return None
        self.window_.push(AddCharacter(self.project, ref))
        self.window_.status(f"character {name} written to {ref.folder}")
        return ref

    def learn(self, transitions: list[tuple[str, str]] | None = None) -> int | None:
        """Learn FTFs on the task runner; the task id, or None when there is nothing to learn."""
        if transitions is None:
            transitions = default_transitions(self.project)
        if not transitions:
            self.window_.status("tag two photos of one person with the 'from' state and another first")
            return None
        try:
            jobs = learning_jobs(self.project, transitions)
        except ShowFaceError as exc:
            self.window_.show_error(exc)
            return None

        project = self.project

        def done(learned: dict) -> None:
            if not learned or project is not self.project:
                return  # cancelled, or another project was opened meanwhile
            stack = self.window_.undo_stack
            stack.beginMacro(f"learn {len(learned)} FTF(s)")
            for name, ftf in learned.items():
                self.window_.push(PutFtf(project, name, ftf))
            stack.endMacro()
            self.window_.status(f"learned {', '.join(learned)}")
        return self.window_.runner.run(f"learning {len(jobs)} FTF(s)", learn_jobs, jobs,
                                       on_done=done, on_error=self.window_.show_error)
