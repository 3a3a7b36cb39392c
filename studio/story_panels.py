"""Story authoring in the main window: the timeline, properties, XML and preview docks, the Story
menu and the export dialog, all sharing one StorySession.

    install_story_panels(window)     # called once from MainWindow.__init__

The Templates dock (studio.timeline.templates_panel) edits the model's templates without XML.

The window's undo stack gets every edit (window.push); its shutdown also stops the preview.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QFileDialog

from core.authoring.layout import Block
from core.authoring.template_edits import part_at
from core.errors import ShowFaceError
from core.fml import parse
from core.paths import ASSETS
from studio.export.dialog import ExportDialog
from studio.preview.panel import PreviewPanel
from studio.timeline.panel import TimelinePanel
from studio.timeline.properties import PropertiesPanel
from studio.timeline.session import EMPTY_STORY, StorySession
from studio.timeline.templates_panel import TemplatesPanel
from studio.xmlview.xml_view import XmlView

DEMO_STORY = ASSETS / "stories" / "demo.fml"


class StoryPanels:
    def __init__(self, window):
        self.window = window
        self.session = StorySession(window)
        self.timeline = TimelinePanel(self.session)
        self.properties = PropertiesPanel(self.session)
        self.xml = XmlView(self.session)
        self.templates = TemplatesPanel(self.session, self.timeline)
        self.preview = PreviewPanel(self.session)
        right = Qt.DockWidgetArea.RightDockWidgetArea
        self.timeline_dock = window.add_dock(self.timeline, "Timeline", Qt.DockWidgetArea.BottomDockWidgetArea)
        self.preview_dock = window.add_dock(self.preview, "Preview", right)
        self.properties_dock = window.add_dock(self.properties, "Properties", right)
        self.xml_dock = window.add_dock(self.xml, "FML source", right)
        self.templates_dock = window.add_dock(self.templates, "Templates", right)
        window.tabifyDockWidget(self.properties_dock, self.xml_dock)
        window.tabifyDockWidget(self.xml_dock, self.templates_dock)
        self.properties_dock.raise_()
        # the story is the studio's centre: give the timeline room under the editor tabs (once
        # the window has its size; a saved window state wins over this)
        QTimer.singleShot(0, self.arrange_docks)
        self.timeline.scene.edit_requested.connect(self.edit_properties)
        self.templates.on_edit = self.edit_properties
        self.export_dialog: ExportDialog | None = None
        self._menu()
        window.project_changed.connect(self.project_changed)
        self.project_changed(window.project)

    def arrange_docks(self) -> None:
        window = self.window
        if window.settings.value("window_state") is not None:
            return
        if window.height() < 900:
            # a laptop screen: the preview has the right column to itself; the block's
            # properties and the XML are tabs beside the history, on the left
            left = Qt.DockWidgetArea.LeftDockWidgetArea
            for dock in (self.properties_dock, self.xml_dock, self.templates_dock):
                window.addDockWidget(left, dock)    # (tabifying across areas is ignored)
                window.tabifyDockWidget(window.undo_dock, dock)
            self.properties_dock.raise_()
        window.resizeDocks([self.timeline_dock], [max(260, window.height() * 2 // 5)],
                           Qt.Orientation.Vertical)
        window.resizeDocks([self.preview_dock], [max(400, window.width() * 3 // 10)],
                           Qt.Orientation.Horizontal)
        window.resizeDocks([window.images_dock], [max(250, window.width() // 6)],
                           Qt.Orientation.Horizontal)
        if window.height() >= 900:
            window.resizeDocks([self.preview_dock, self.properties_dock], [2, 1],
                               Qt.Orientation.Vertical)

    def edit_properties(self, block) -> None:
        found = part_at(self.session.doc, block.path) if isinstance(block, Block) and \
            not block.editable else None
        if found is not None:        # a block a behaviour plays: edit it in its template
            item = self.templates.item_of(found[1])
            if item is not None:
                self.templates.tree.setCurrentItem(item)     # selects the TemplatePart
        else:
            self.session.select(block)
        self.properties_dock.show()
        self.properties_dock.raise_()
        QTimer.singleShot(0, self.properties.focus_first)   # after the view has taken the click

    def _menu(self) -> None:
        menu = self.window.menuBar().addMenu("&Story")
        menu.addAction("&New story", self.new_story)
        menu.addAction("&Open story…", self.ask_open)
        menu.addAction("&Save story", self.save_story, QKeySequence("Ctrl+Alt+S"))
        menu.addAction("Save story &as…", self.ask_save_as)
        menu.addSeparator()
        menu.addAction("&Export…", self.show_export, QKeySequence("Ctrl+E"))
        menu.addSeparator()
        menu.addAction("&Play / pause", self.preview.toggle_play, QKeySequence("Ctrl+Space"))
        self.menu = menu

    # ---- stories ---------------------------------------------------------------------------
    def project_changed(self, project) -> None:
        """Open the project's first story, else the bundled demo story (unsaved)."""
        for rel in getattr(project, "stories", []):
            path = project.folder / rel if project.folder else Path(rel)
            if path.is_file():
                self.open_story(path)
                return
        try:
            doc = parse(DEMO_STORY.read_bytes(), source=DEMO_STORY)
        except (ShowFaceError, OSError):
            doc = parse(EMPTY_STORY)
        self.session.set_document(doc, None)

    def new_story(self) -> None:
        self.session.set_document(parse(EMPTY_STORY), None)

    def open_story(self, path) -> bool:
        try:
            self.session.open(path)
        except ShowFaceError as exc:
            self.window.show_error(exc, "Cannot open the story")
            return False
        self.window.status(f"story {path}")
        return True

    def ask_open(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self.window, "Open a story", "", "FML stories (*.fml)")
        if path:
            self.open_story(path)

    def save_story(self) -> None:
        if self.session.path is None:
            self.ask_save_as()
            return
        try:
            self.window.status(f"saved {self.session.save()}")
        except (ShowFaceError, OSError) as exc:
            self.window.show_error(exc, "Cannot save the story")

    def suggested_story_path(self) -> Path | None:
        """Where "Save story as" starts: the story's own file, else a new name in the project's
        stories folder (made now: a file dialog given a missing folder opens the current one)."""
        if self.session.path is not None:
            return self.session.path
        folder = self.window.project.folder
        if folder is None:
            return None
        stories = Path(folder) / "stories"
        try:
            stories.mkdir(parents=True, exist_ok=True)
        except OSError:
            return None
        path, n = stories / "story.fml", 1
        while path.exists():
            n += 1
            path = stories / f"story-{n}.fml"
        return path

    def ask_save_as(self) -> None:
        start = self.suggested_story_path()
        path, _ = QFileDialog.getSaveFileName(self.window, "Save the story", str(start or ""),
                                              "FML stories (*.fml)")
        if path:
            self.save_as(path)

    def save_as(self, path) -> bool:
        """Save the story to `path`; inside the project folder it is listed in the project."""
        path = Path(path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self.window.status(f"saved {self.session.save(path)}")
        except (ShowFaceError, OSError) as exc:
            self.window.show_error(exc, "Cannot save the story")
            return False
        project = self.window.project
        if project.folder is not None:
            try:
                rel = path.resolve().relative_to(Path(project.folder).resolve()).as_posix()
            except ValueError:
                return True
            if rel not in project.stories:
                from core.project.commands import AddStory
                self.window.push(AddStory(project, rel))
        return True

    def show_export(self) -> ExportDialog:
        if self.export_dialog is None:
            self.export_dialog = ExportDialog(self.session, self.window.runner, self.window)
        self.export_dialog.show()
        return self.export_dialog

    def shutdown(self) -> None:
        self.preview.shutdown()
        self.session.shutdown()


def install_story_panels(window) -> StoryPanels:
    panels = StoryPanels(window)
    window.story = panels
    window_shutdown = window.shutdown

    def shutdown() -> None:          # stop the preview's threads with the window's own
        panels.shutdown()
        window_shutdown()
    window.shutdown = shutdown
    return panels
