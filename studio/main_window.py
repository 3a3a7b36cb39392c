"""The main window: the project, its undo stack, the task runner, dockable panels and menus.

For other panels (studio part 2): `window.project` is the open core Project (replaced on open:
listen to `project_changed`), `window.push(command)` applies a core Command undoably,
`window.add_dock(widget, title)` adds a dock, `window.add_tab(widget, title)` a central page,
`window.runner` runs long work, `window.status()`
and `window.show_error()` talk to the user.
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QSettings, Qt, QTimer, Signal
from PySide6.QtGui import QUndoStack
from PySide6.QtWidgets import (QDockWidget, QFileDialog, QMainWindow, QMessageBox, QTabWidget,
                               QUndoView, QWidget)

from core.commands import Command
from core.errors import ShowFaceError
from core.project import Project, store
from studio.editor.feature_editor import FeatureEditor
from studio.images.image_sets_panel import ImageSetsPanel
from studio.menus import help_text, install_menus
from studio.runner import TaskProgress, TaskRunner
from studio.tester.ftf_tester import FtfTester
from studio.undo import push as push_on

RECENT_KEY = "recent_projects"
MAX_RECENT = 8


class MainWindow(QMainWindow):
    project_changed = Signal(object)   # the new core Project

    def __init__(self, settings: QSettings | None = None, autosave_ms: int = 30_000):
        super().__init__()
        self.settings = settings or QSettings("ShowFace", "ShowFace Studio")
        self.project = Project()
        self.undo_stack = QUndoStack(self)
        self.runner = TaskRunner(self)
        self.messages: list[str] = []   # every error or warning shown, newest last
        self._recovered = False
        self.auto_guess = True   # imported photos without features start from the automatic guess
        self._fit_to_screen()

        self.editor = FeatureEditor(self)
        self.tester = FtfTester(self)
        self.tabs = QTabWidget()
        self.tabs.addTab(self.editor, "Feature editor")
        self.tabs.addTab(self.tester, "FTF tester")
        self.setCentralWidget(self.tabs)
        self.setDockNestingEnabled(True)
        self.images_panel = ImageSetsPanel(self)
        self.images_dock = self.add_dock(self.images_panel, "Model image sets",
                                         Qt.DockWidgetArea.LeftDockWidgetArea)
        self.undo_view = QUndoView(self.undo_stack)
        self.undo_dock = self.add_dock(self.undo_view, "History", Qt.DockWidgetArea.LeftDockWidgetArea)
        self.images_panel.image_selected.connect(self.show_image)
        self.tabs.currentChanged.connect(self._tab_changed)

        self.progress = TaskProgress(self.runner)
        self.statusBar().addPermanentWidget(self.progress)
        self.undo_stack.cleanChanged.connect(self._clean_changed)
        self._make_menus()
        self.autosave_timer = QTimer(self)
        self.autosave_timer.setInterval(autosave_ms)
        self.autosave_timer.timeout.connect(self.autosave_now)
        self.autosave_timer.start()
        self._attach(self.project)
        from studio.story_panels import install_story_panels  # story authoring (studio part 2)
        install_story_panels(self)
        from studio.voice.voice_panel import install_voice_panel  # a character's voice
        install_voice_panel(self)
        geometry, state = self.settings.value("geometry"), self.settings.value("window_state")
        if geometry is not None:
            self.restoreGeometry(geometry)
        if state is not None:
            self.restoreState(state)

    def _fit_to_screen(self) -> None:
        """A first size that fits the screen (1366×768 laptops too); a saved geometry wins."""
        from PySide6.QtGui import QGuiApplication
        screen = QGuiApplication.primaryScreen()
        avail = screen.availableGeometry() if screen is not None else None
        if avail is None or avail.width() < 200:
            self.resize(1400, 880)
            return
        self.resize(min(1800, avail.width()), min(1040, avail.height() - 30))

    # --- API for panels -------------------------------------------------------------------
    def push(self, command: Command) -> None:
        push_on(self.undo_stack, command)

    def add_dock(self, widget: QWidget, title: str,
                 area: Qt.DockWidgetArea = Qt.DockWidgetArea.RightDockWidgetArea) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(title.replace(" ", "_"))
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        if hasattr(self, "view_menu"):
            self.view_menu.addAction(dock.toggleViewAction())
        return dock

    def add_tab(self, widget: QWidget, title: str) -> int:
        """A page beside the feature editor and the FTF tester; its index."""
        return self.tabs.addTab(widget, title)

    def status(self, message: str, ms: int = 6000) -> None:
        self.statusBar().showMessage(message, ms)

    def show_error(self, error, title: str = "ShowFace Studio") -> QMessageBox:
        """A message that does not block (tests and long tasks go on); kept in `messages`."""
        text = str(error)
        self.messages.append(text)
        self.status(text.splitlines()[0] if text else title)
        box = QMessageBox(QMessageBox.Icon.Warning, title, text, QMessageBox.StandardButton.Ok, self)
        box.setAttribute(Qt.WidgetAttribute.WA_DeleteOnClose)
        box.open()
        self.last_message_box = box
        return box

    @property
    def modified(self) -> bool:
        return self._recovered or not self.undo_stack.isClean()

    # --- questions (tests replace these) ------------------------------------------------------
    def ask_recover(self, folder: Path) -> bool:
        return QMessageBox.question(
            self, "Recover unsaved changes?",
            f"{folder} has changes that were not saved when ShowFace Studio last stopped.\n"
            "Recover them?") == QMessageBox.StandardButton.Yes

    def ask_salvage(self, error: ShowFaceError) -> bool:
        return QMessageBox.question(
            self, "Cannot read the project file",
            f"{error}\n\nRebuild the project from the photos, features and FTFs in its folder?"
        ) == QMessageBox.StandardButton.Yes

    def ask_unsaved(self) -> str:
        """'save', 'discard' or 'cancel'."""
        answer = QMessageBox.question(
            self, "Unsaved changes", f"Save the changes to {self.project.name}?",
            QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Discard
            | QMessageBox.StandardButton.Cancel)
        return {QMessageBox.StandardButton.Save: "save",
                QMessageBox.StandardButton.Discard: "discard"}.get(answer, "cancel")

    def ask_folder(self, caption: str) -> str:
        return QFileDialog.getExistingDirectory(self, caption)

    # --- the project --------------------------------------------------------------------------
    def _attach(self, project: Project) -> None:
        old = self.project
        for event, slot in self._slots(old):
            event.disconnect(slot)
        self.project = project
        for event, slot in self._slots(project):
            event.connect(slot)
        self.undo_stack.clear()
        self.images_panel.refresh()
        images = project.images()
        self.show_image(images[0].id if images else None)
        if images:
            self.images_panel.select(images[0].id)
        self.tester.refresh()
        self._update_title()
        self.project_changed.emit(project)

    def _slots(self, project: Project):
        return [(project.events.features, self.editor.on_features_changed),
                (project.events.features, self.images_panel.update_marked),
                (project.events.images, self.images_panel.refresh),
                (project.events.images, self._images_changed),
                (project.events.ftfs, self.tester.refresh),
                (project.events.characters, self.images_panel.refresh_characters)]

    def _images_changed(self, _set_name: str) -> None:
        if self.editor.image_id is not None and self.editor.image_id not in {
                im.id for im in self.project.images()}:
            self.show_image(None)

    def show_image(self, image_id: str | None) -> None:
        self.editor.show_image(image_id)
        if image_id is not None:
            self.status(f"editing {image_id}")

    def set_project(self, project: Project, recovered: bool = False) -> None:
        self._attach(project)
        self._recovered = recovered
        self._update_title()
        if project.problems:
            self.show_error("Some parts of the project could not be read; the rest is open:\n"
                            + "\n".join(project.problems), "Project opened with problems")

    def open_project(self, folder: str | Path) -> bool:
        """Open a project folder; on a bad project.json the current project stays open."""
        folder = Path(folder)
        recovered = False
        try:
            if store.has_recovery(folder) and self.ask_recover(folder):
                project, recovered = store.recover(folder), True
            else:
                project = store.load(folder)
        except ShowFaceError as exc:
            if not ((folder / "images").is_dir() and self.ask_salvage(exc)):
                self.show_error(exc, "Cannot open the project")
                return False
            project, recovered = store.salvage(folder, exc), True
        self.set_project(project, recovered)
        self._add_recent(project.folder)
        self.status(f"opened {project.folder}")
        return True

    def new_project(self, folder: str | Path) -> None:
        folder = Path(folder)
        project = Project(folder.name, folder)
        store.save(project)
        self.set_project(project)
        self._add_recent(folder)

    def save(self) -> bool:
        if self.project.folder is None:
            return self.save_as()
        return self._save_to(None)

    def save_as(self, folder: str | Path | None = None) -> bool:
        folder = folder or self.ask_folder("Save the project in a folder")
        return bool(folder) and self._save_to(Path(folder))

    def _save_to(self, folder: Path | None) -> bool:
        old = self.project.folder
        try:
            target = store.save(self.project, folder)
        except (ShowFaceError, OSError) as exc:
            self.show_error(exc, "Cannot save the project")
            return False
        if old is not None and folder is not None and old != target:
            store.discard_recovery(old)
        self.undo_stack.setClean()
        self._recovered = False
        self._update_title()
        self._add_recent(target)
        self.images_panel.refresh()
        self.status(f"saved {target}")
        return True

    def autosave_now(self) -> None:
        if self.modified and self.project.folder is not None:
            try:
                store.autosave(self.project)
                self.status("autosaved to the recovery file", 2000)
            except OSError as exc:
                self.status(f"autosave failed: {exc}")

    def _clean_changed(self, _clean: bool) -> None:
        self._update_title()

    def _tab_changed(self, index: int) -> None:
        if self.tabs.widget(index) is self.tester:
            self.tester.refresh()

    def _update_title(self) -> None:
        where = f" — {self.project.folder}" if self.project.folder else ""
        self.setWindowTitle(f"ShowFace Studio — {self.project.name}[*]{where}")
        self.setWindowModified(self.modified)

    # --- recent projects ------------------------------------------------------------------------
    def recent_projects(self) -> list[str]:
        value = self.settings.value(RECENT_KEY, [])
        items = [value] if isinstance(value, str) else list(value or [])
        return [p for p in items if p]

    def _add_recent(self, folder: Path | None) -> None:
        if folder is None:
            return
        items = [str(folder)] + [p for p in self.recent_projects() if p != str(folder)]
        self.settings.setValue(RECENT_KEY, items[:MAX_RECENT])
        self.fill_recent_menu()

    def fill_recent_menu(self) -> None:
        self.recent_menu.clear()
        for path in self.recent_projects():
            self.recent_menu.addAction(path, lambda p=path: self.open_checked(p))
        self.recent_menu.setEnabled(bool(self.recent_projects()))

    def open_checked(self, folder: str) -> None:
        if self.may_discard():
            self.open_project(folder)

    def may_discard(self) -> bool:
        if not self.modified:
            return True
        answer = self.ask_unsaved()
        return answer == "discard" or (answer == "save" and self.save())

    # --- menus -----------------------------------------------------------------------------------
    def _make_menus(self) -> None:
        install_menus(self)

    def show_help(self) -> None:
        box = QMessageBox(QMessageBox.Icon.Information, "ShowFace Studio help", help_text(self),
                          QMessageBox.StandardButton.Ok, self)
        box.setAttribute(Qt.WidgetAttribute.WA_DeleteOnClose)
        box.open()

    # --- closing --------------------------------------------------------------------------------
    def closeEvent(self, event) -> None:
        if not self.may_discard():
            event.ignore()
            return
        self.settings.setValue("geometry", self.saveGeometry())
        self.settings.setValue("window_state", self.saveState())
        self.shutdown()
        if self.project.folder is not None:  # saved or discarded on purpose: nothing to recover
            store.discard_recovery(self.project.folder)
        event.accept()

    def shutdown(self) -> None:
        """Stop the timer and every worker thread (waits for them)."""
        if getattr(self, "_shut_down", False):
            return
        self._shut_down = True
        self.autosave_timer.stop()
        self.undo_stack.cleanChanged.disconnect(self._clean_changed)
        self.runner.shutdown()
        self.tester.shutdown()
