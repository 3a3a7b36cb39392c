"""The feature editor: a list of the features (which are done) beside the canvas, and the
marking actions (smooth, snap to edges, mirror, automatic first guess, regions overlay)."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QLabel, QListWidget, QListWidgetItem, QSplitter, QVBoxLayout, QWidget

from core.errors import ShowFaceError
from core.face.editing import ReplaceLines, snap_lines
from core.face.features import LINE_NAMES, LINE_SEGMENTS, POINT_FDPS, POINT_NAMES
from core.project.photos import read_rgb
from studio.editor import marking_ops
from studio.editor.feature_canvas import FeatureCanvas

DONE, TODO = "\u2713", "\u2003"


class FeatureList(QListWidget):
    """Every feature of Table 4-2; a tick for those marked on the current photo."""

    def __init__(self, parent=None):
        super().__init__(parent)
        for name in LINE_NAMES + POINT_NAMES:
            item = QListWidgetItem(name)
            item.setData(Qt.ItemDataRole.UserRole, name)
            if name in POINT_FDPS:
                item.setToolTip(f"point, MPEG-4 FDP {POINT_FDPS[name]}: click on the photo to place it")
            else:
                item.setToolTip(f"line of {LINE_SEGMENTS[name]} segment(s) (thesis Table 4-2): "
                                "click points along it, then Smooth (S) or Snap (E)")
            self.addItem(item)
        self.setMinimumWidth(150)
        self.setMaximumWidth(210)

    def set_done(self, done: set[str]) -> None:
        for row in range(self.count()):
            item = self.item(row)
            name = item.data(Qt.ItemDataRole.UserRole)
            item.setText(f"{DONE if name in done else TODO} {name}")

    def current_name(self) -> str | None:
        item = self.currentItem()
        return None if item is None else item.data(Qt.ItemDataRole.UserRole)

    def select_name(self, name: str | None) -> None:
        for row in range(self.count()):
            if self.item(row).data(Qt.ItemDataRole.UserRole) == name:
                self.setCurrentRow(row)
                return
        self.setCurrentRow(-1)


class FeatureEditor(QWidget):
    image_shown = Signal(str)

    def __init__(self, window, parent=None):
        super().__init__(parent)
        self.window_ = window
        self.image_id: str | None = None
        self.photo = None
        self.list = FeatureList()
        self.canvas = FeatureCanvas(window.push)
        self.header = QLabel()
        self.header.setTextFormat(Qt.TextFormat.PlainText)
        canvas_box = QWidget()
        column = QVBoxLayout(canvas_box)
        column.setContentsMargins(0, 0, 0, 0)
        column.addWidget(self.header)
        column.addWidget(self.canvas, 1)
        splitter = QSplitter()
        splitter.addWidget(self.list)
        splitter.addWidget(canvas_box)
        splitter.setStretchFactor(1, 1)
        splitter.setSizes([170, 1000])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(splitter)
        self.list.currentItemChanged.connect(lambda *_: self._feature_selected())
        self.canvas.feature_clicked.connect(self.list.select_name)
        self.canvas.status.connect(window.status)
        self.canvas.zoomed.connect(lambda _s: self._update_header())
        self.actions_ = self._make_actions()
        self.addActions(self.actions_)

    # --- actions --------------------------------------------------------------------------
    def _make_actions(self) -> list[QAction]:
        def act(text, key, slot, tip, checkable=False):
            a = QAction(text, self)
            a.setShortcut(QKeySequence(key))
            # only while working in the editor: other panels (the timeline) use single keys too
            a.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
            a.setToolTip(f"{tip} ({key})")
            a.setStatusTip(tip)
            a.setCheckable(checkable)
            (a.toggled if checkable else a.triggered).connect(slot)
            return a
        self.smooth_action = act("Smooth", "S", lambda: self.smooth(False), "smooth the selected line")
        self.smooth_all_action = act("Smooth all", "Shift+S", lambda: self.smooth(True), "smooth every line")
        self.snap_action = act("Snap", "E", lambda: self.snap(False), "snap the selected line to edges")
        self.snap_all_action = act("Snap all", "Shift+E", lambda: self.snap(True), "snap every line to edges")
        self.mirror_action = act("Mirror", "M", self.mirror, "copy a left feature mirrored to the right")
        self.detect_action = act("Guess", "D", lambda: self.detect(), "automatic first guess of all features")
        self.regions_action = act("Regions", "R", self.canvas.set_show_regions,
                                  "show the facial regions and patches", checkable=True)
        self.clear_action = act("Clear", "Shift+Del", self.clear_feature,
                                "remove the selected line or point to mark it again")
        self.fit_action = act("Fit", "F", self.canvas.fit, "fit the photo in the view")
        self.next_action = act("Next feature", "]", lambda: self._step(1), "select the next feature")
        self.prev_action = act("Previous feature", "[", lambda: self._step(-1), "select the previous feature")
        return [self.smooth_action, self.smooth_all_action, self.snap_action, self.snap_all_action,
                self.mirror_action, self.detect_action, self.regions_action, self.fit_action,
                self.clear_action,
                self.next_action, self.prev_action]

    def _feature_selected(self) -> None:
        name = self.list.current_name()
        self.canvas.select(name)
        f = self._features()
        if name is None or f is None:
            return
        if name in POINT_FDPS:
            self.window_.status(f"{name}: click on the photo to place it, drag to move it")
        elif name not in f.lines:
            order = ("clockwise from the top of the head" if name == "Head"
                     else "from the image's left" if name not in ("LeftEar", "RightEar") else "")
            self.window_.status(f"{name}: click points along it on the photo {order}".rstrip())
        else:
            self.window_.status(f"{name}: {len(f.lines[name].points)} points — drag, click a segment "
                                "to insert, right-click to delete")

    def _step(self, delta: int) -> None:
        row = (self.list.currentRow() + delta) % self.list.count()
        self.list.setCurrentRow(row)

    # --- the photo --------------------------------------------------------------------------
    @property
    def project(self):
        return self.window_.project

    def _notify(self, image_id: str):
        return lambda name: self.project.events.features.emit(image_id, name)

    def show_image(self, image_id: str | None) -> None:
        self.image_id = image_id
        if image_id is None:
            self.photo = None
            self.canvas.set_photo(None)
            self.canvas.set_features(None, None)
            self.list.set_done(set())
            self._update_header()
            return
        image = self.project.image(image_id)
        try:
            self.photo = read_rgb(self.project.path(image.image))
        except ShowFaceError as exc:
            self.photo = None
            self.window_.status(str(exc))
        self.canvas.set_photo(self.photo)
        self.canvas.set_features(image.features, self._notify(image_id))
        self.list.set_done(image.done())
        self._update_header()
        self.image_shown.emit(image_id)

    def _update_header(self) -> None:
        if self.image_id is None:
            self.header.setText("no photo: import one in Model image sets")
            return
        image = self.project.image(self.image_id)
        self.header.setText(f"{image.image}  ·  {image.state}  ·  {len(image.done())}/"
                            f"{self.list.count()} features marked  ·  zoom "
                            f"{self.canvas.scale_factor * 100:.0f}%"
                            + (f"  ·  ⚠ {image.problem}" if image.problem else ""))

    def on_features_changed(self, image_id: str, name: str) -> None:
        if image_id != self.image_id:
            return
        self.canvas.redraw_feature(name)
        if self.canvas.show_regions:
            self.canvas.set_show_regions(True)
        self.list.set_done(self.project.image(image_id).done())
        self._update_header()

    # --- marking actions ------------------------------------------------------------------------
    def _features(self):
        return None if self.image_id is None else self.project.image(self.image_id).features

    def _targets(self, every: bool) -> list[str]:
        f = self._features()
        if f is None:
            return []
        if every:
            return [n for n in f.lines if len(f.lines[n].points) >= 2]
        name = self.list.current_name()
        return [name] if name in f.lines else []

    def _replace(self, lines: dict, label: str, points: dict | None = None) -> None:
        f = self._features()
        command = ReplaceLines(f, lines, points, label=label, notify=self._notify(self.image_id))
        if not command.is_empty:
            self.window_.push(command)

    def smooth(self, every: bool) -> None:
        names = self._targets(every)
        if not names:
            self.window_.status("select a marked line first")
            return
        try:
            f = self._features()
            self._replace({n: marking_ops.smooth(n, f.lines[n]) for n in names},
                          "smooth all lines" if every else f"smooth {names[0]}")
        except ShowFaceError as exc:
            self.window_.show_error(exc)
            return
        self.window_.status(f"smoothed {', '.join(names)}")

    def snap(self, every: bool) -> None:
        names = self._targets(every)
        if not names or self.photo is None:
            self.window_.status("select a marked line of a photo first")
            return
        if not marking_ops.available("snap"):
            self.window_.show_error("snapping needs core.face.marking, which this build lacks")
            return
        original = self._features()

        def done(lines):
            if lines and original is self._features():  # still the photo it was run on
                self._replace(lines, "snap all lines" if every else f"snap {names[0]}")
                self.window_.status(f"snapped {len(lines)} line(s) to edges")
        self.window_.runner.run("snapping to edges", snap_lines, original.copy(), names, self.photo,
                                on_done=done, on_error=self.window_.show_error)

    def clear_feature(self) -> None:
        name, f = self.list.current_name(), self._features()
        if f is None or (name not in f.lines and name not in f.points):
            self.window_.status("select a marked feature to clear")
            return
        if name in f.lines:
            self._replace({name: None}, f"clear {name}")
        else:
            self._replace({}, f"clear {name}", {name: None})
        self.window_.status(f"{name} cleared: click on the photo to mark it again")

    def mirror(self) -> None:
        name = self.list.current_name()
        f = self._features()
        if f is None or name not in f.lines:
            self.window_.status("select a marked left (or right) line to mirror")
            return
        try:
            target, line = marking_ops.mirror(f, name)
        except ShowFaceError as exc:
            self.window_.show_error(exc)
            return
        self._replace({target: line}, f"mirror {name} to {target}")
        self.list.select_name(target)

    def detect(self, image_id: str | None = None) -> int | None:
        """Automatic first guess for a photo (the shown one by default), on the task runner.
        The guess replaces the photo's lines and points in one undoable step."""
        image_id = image_id or self.image_id
        if image_id is None:
            self.window_.status("open a photo first")
            return None
        project, image = self.project, self.project.image(image_id)
        try:
            photo = self.photo if image_id == self.image_id and self.photo is not None \
                else read_rgb(project.path(image.image))
        except ShowFaceError as exc:
            self.window_.show_error(exc)
            return None
        original = image.features

        def done(found):
            if found is None or project is not self.project or image.features is not original:
                return  # cancelled, or the photo is gone or was reloaded meanwhile
            command = ReplaceLines(original, dict(found.lines), dict(found.points),
                                   label=f"automatic first guess ({image_id})",
                                   notify=self._notify(image_id))
            self.window_.push(command)
            self.window_.status(f"first guess for {image_id}: {len(found.lines)} lines, "
                                f"{len(found.points)} points")
        return self.window_.runner.run(f"finding the face in {image_id}", marking_ops.detect, photo,
                                       on_done=done, on_error=self.window_.show_error)
