"""FTF testing: a base photo, one amount slider per FTF, the transformed photo updating while a
slider moves (through the slicer), the transformed features over it, and beside it the real
photo of the target state when the project has one."""
from __future__ import annotations

import hashlib

from PySide6.QtCore import Qt
from PySide6.QtGui import QCursor
from PySide6.QtWidgets import (QCheckBox, QComboBox, QGridLayout, QHBoxLayout, QLabel, QMenu,
                               QPushButton, QScrollArea, QSizePolicy, QSlider, QSplitter, QVBoxLayout, QWidget)

from core.errors import ShowFaceError
from core.project.commands import PutFtf
from core.project.photos import read_rgb
from studio.editor.feature_items import FeatureItems
from studio.editor.photo_view import PhotoView
from studio.qimage import rgb_to_pixmap
from studio.tester.slicer import FtfSlicer


class FtfTester(QWidget):
    def __init__(self, window, parent=None):
        super().__init__(parent)
        self.window_ = window
        self.slicer = FtfSlicer(self)
        self.base = QComboBox()
        self.base.setToolTip("the photo the FTFs are applied to")
        self.sliders: dict[str, QSlider] = {}
        self.values: dict[str, QLabel] = {}
        self.slider_box = QWidget()
        self.slider_grid = QGridLayout(self.slider_box)
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.slider_box)
        scroll.setMaximumWidth(300)
        self.result_view = PhotoView()
        self.target_view = PhotoView()
        self.result_caption = QLabel("transformed")
        self.target_caption = QLabel("")
        self._overlay: dict[str, FeatureItems] = {}
        self._photo = None
        self._photo_id: str | None = None
        self._target_for: str | None = None
        self.last_result = None

        left = QVBoxLayout()
        left.addWidget(QLabel("Base photo"))
        left.addWidget(self.base)
        left.addWidget(QLabel("FTF amounts (%)"))
        left.addWidget(scroll, 1)
        self.reset_button = QPushButton("All amounts to 0")
        self.reset_button.clicked.connect(self.reset_amounts)
        left.addWidget(self.reset_button)
        self.show_features = QCheckBox("Draw the transformed features")
        self.show_features.setChecked(True)
        self.show_features.toggled.connect(self._overlay_visible)
        left.addWidget(self.show_features)
        views = QSplitter()
        self.views = views
        for caption, view in ((self.result_caption, self.result_view),
                              (self.target_caption, self.target_view)):
            box = QWidget()
            col = QVBoxLayout(box)
            col.setContentsMargins(0, 0, 0, 0)
            # a long caption wraps: unwrapped, its width squeezed the other photo to a sliver
            caption.setWordWrap(True)
            caption.setMinimumWidth(80)
            caption.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
            col.addWidget(caption)
            col.addWidget(view, 1)
            views.addWidget(box)
        for index in (0, 1):
            views.setStretchFactor(index, 1)
        views.setSizes([600, 600])
        views.setChildrenCollapsible(False)
        layout = QHBoxLayout(self)
        layout.addLayout(left)
        layout.addWidget(views, 1)
        self._link_views(self.result_view, self.target_view)
        self.base.currentIndexChanged.connect(lambda _i: self._base_changed())
        self.slicer.ready.connect(self._show_result)
        self.slicer.failed.connect(self.window_.status)

    @staticmethod
    def _link_views(a: PhotoView, b: PhotoView) -> None:
        """Zoom and pan the two photos together, so the same spot is compared."""
        def follow(src: PhotoView, dst: PhotoView) -> None:
            def zoomed(_scale: float) -> None:
                dst._auto_fit = src._auto_fit  # a zoomed pair stays zoomed when resized
                if dst.transform() != src.transform():
                    dst.setTransform(src.transform())
            src.zoomed.connect(zoomed)
            for bar, other in ((src.horizontalScrollBar(), dst.horizontalScrollBar()),
                               (src.verticalScrollBar(), dst.verticalScrollBar())):
                bar.valueChanged.connect(other.setValue)
        follow(a, b)
        follow(b, a)

    @property
    def project(self):
        return self.window_.project

    # --- filling in from the project ------------------------------------------------------------
    def refresh(self, *_args) -> None:
        current = self.base.currentData()
        self.base.blockSignals(True)
        self.base.clear()
        for im in self.project.images():
            if im.features.lines:
                self.base.addItem(f"{self.project.set_of(im.id).name} / {im.id} ({im.state})", im.id)
        index = self.base.findData(current)
        self.base.setCurrentIndex(index if index >= 0 else 0)
        self.base.blockSignals(False)
        self._rebuild_sliders()
        self._base_changed()

    def _rebuild_sliders(self) -> None:
        old = {n: s.value() for n, s in self.sliders.items()}
        while self.slider_grid.count():
            self.slider_grid.takeAt(0).widget().deleteLater()
        self.sliders.clear()
        self.values.clear()
        for row, name in enumerate(sorted(self.project.ftfs)):
            slider = QSlider(Qt.Orientation.Horizontal)
            slider.setRange(-50, 150)
            slider.setValue(old.get(name, 0))
            value = QLabel(f"{slider.value()}")
            value.setMinimumWidth(30)
            slider.valueChanged.connect(lambda v, lab=value: (lab.setText(str(v)), self.update_result()))
            label = QLabel(name)
            ftf = self.project.ftfs[name]
            label.setToolTip(f"{getattr(ftf, 'from_state', '?')} → {getattr(ftf, 'state', name)}, "
                             f"learned from {', '.join(getattr(ftf, 'models', [])) or 'unknown'}"
                             "\nright-click to remove it from the library")
            label.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
            label.customContextMenuRequested.connect(lambda _pos, n=name: self._ask_remove(n))
            self.slider_grid.addWidget(label, row, 0)
            self.slider_grid.addWidget(slider, row, 1)
            self.slider_grid.addWidget(value, row, 2)
            self.sliders[name], self.values[name] = slider, value
        self.slider_grid.setRowStretch(len(self.sliders), 1)

    def _base_changed(self) -> None:
        image_id = self.base.currentData()
        self._photo, self._photo_id = None, image_id
        if image_id is not None:
            try:
                self._photo = read_rgb(self.project.path(self.project.image(image_id).image))
            except ShowFaceError as exc:
                self.window_.status(str(exc))
        self.result_view.set_photo(self._photo)
        self.update_result()

    def set_amount(self, name: str, percent: int) -> None:
        self.sliders[name].setValue(percent)

    def reset_amounts(self) -> None:
        for slider in self.sliders.values():
            slider.blockSignals(True)  # one transform for all, not one per slider
            slider.setValue(0)
            slider.blockSignals(False)
        for name, label in self.values.items():
            label.setText("0")
        self.update_result()

    def _ask_remove(self, name: str) -> None:
        menu = QMenu(self)
        menu.addAction(f"Remove {name} from the library",
                       lambda: self.window_.push(PutFtf(self.project, name, None)))
        menu.popup(QCursor.pos())

    # --- the live transform ----------------------------------------------------------------------
    def _base_key(self, image_id: str) -> tuple:
        f = self.project.image(image_id).features
        digest = hashlib.sha1(f.all_points().tobytes() + ",".join(f.lines).encode()).hexdigest()
        return (image_id, digest)

    def update_result(self) -> int | None:
        if self._photo is None or self._photo_id is None:
            return None
        terms = [(self.project.ftfs[n], s.value() / 100.0) for n, s in self.sliders.items()
                 if n in self.project.ftfs]
        features = self.project.image(self._photo_id).features
        self._update_target()
        return self.slicer.request(self._base_key(self._photo_id), self._photo, features, terms)

    def _show_result(self, result) -> None:
        self.last_result = result
        self.result_view.photo_item.setPixmap(rgb_to_pixmap(result.image))
        scene = self.result_view.scene()
        for items in self._overlay.values():
            items.clear()
        self._overlay.clear()
        radius = 2.0 / self.result_view.scale_factor
        for name, line in result.features.lines.items():
            self._overlay[name] = FeatureItems(scene, name)
            self._overlay[name].draw_line(line, None, radius, False, show_marks=False)
        for name, xy in result.features.points.items():
            self._overlay[name] = FeatureItems(scene, name)
            self._overlay[name].draw_point(xy, radius, False)
        self._overlay_visible(self.show_features.isChecked())

    def _overlay_visible(self, on: bool) -> None:
        for items in self._overlay.values():
            for item in items.items:
                item.setVisible(on)

    def _update_target(self) -> None:
        """The real photo of the state the strongest FTF leads to, from the base's model person."""
        strongest = max(self.sliders.items(), key=lambda kv: abs(kv[1].value()), default=None)
        photo, caption = self._photo, "base photo (the project has no real photo of this state)"
        if strongest is not None and strongest[1].value() != 0 and self._photo_id is not None:
            state = getattr(self.project.ftfs.get(strongest[0]), "state", None)
            for im in self.project.set_of(self._photo_id).by_state(state or ""):
                try:
                    photo = read_rgb(self.project.path(im.image))
                    caption = f"real {state}: {im.id}"
                    break
                except ShowFaceError:
                    continue
        if caption != self.target_caption.text() or self._target_for != self._photo_id:
            self._target_for = self._photo_id
            self.target_caption.setText(caption)
            self.target_view.set_photo(photo)

    def shutdown(self) -> None:
        self.slicer.shutdown()
