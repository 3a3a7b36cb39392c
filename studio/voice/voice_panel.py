"""The Voice dock: which voice a character of the project speaks with.

Choose an eSpeak NG voice and variant, or a personalized diphone voice built here from the
person's recordings ("Build from recordings…": a folder of NAME.wav + NAME.txt, read and checked
at once, built on the task runner with progress and cancel, stored in the character's folder).
"Use" changes character.json undoably (core.project.characters.SetCharacterVoice) and the open
story speaks with the new voice (studio.voice.story_voice). "Say" auditions a sentence; rate
and pitch apply to the audition only (character.json's voice spec has no place for them yet).
"""
from __future__ import annotations

from pathlib import Path

from PySide6.QtWidgets import (QComboBox, QFormLayout, QHBoxLayout, QLabel, QLineEdit,
                               QPushButton, QSpinBox, QTabWidget, QVBoxLayout, QWidget)

from core.errors import ShowFaceError
from core.project.characters import (SetCharacterVoice, character_path, character_voice,
                                     check_voice, espeak_spec, personal_voices,
                                     store_personal_voice)

SAMPLE = "Hello, I am speaking with my own voice."
NO_VARIANT = "(none)"


def build_voice(recordings, name: str, *, progress, cancelled):
    """The task: a diphone bank from the recordings (core.speech.diphone.bank)."""
    from core.speech.diphone.bank import build_bank
    return build_bank(recordings, progress, cancelled, name=name)


def say(spec: str, base: Path | None, text: str, rate: int | None, pitch: int | None, *,
        progress, cancelled):
    """The task: `text` spoken by the voice `spec` (an Utterance)."""
    from core.speech.voices import load_voice
    espeak = spec.startswith("espeak")
    voice = load_voice(spec, base=base, rate=rate if espeak else None,
                       pitch=pitch if espeak else None)
    progress(0.5)
    return voice.synthesize(text)


class VoicePanel(QWidget):
    def __init__(self, window, parent=None):
        super().__init__(parent)
        self.window_ = window
        self.last_utterance = None      # what "Say" last spoke (tests and the notice read it)
        self.character = QComboBox()
        self.current = QLabel()

        self.espeak_voice = QComboBox()
        self.variant = QComboBox()
        self.rate = QSpinBox()
        self.rate.setRange(80, 450)
        self.rate.setValue(175)
        self.rate.setSuffix(" wpm")
        self.pitch = QSpinBox()
        self.pitch.setRange(0, 99)
        self.pitch.setValue(50)
        self.use_espeak = QPushButton("Use eSpeak voice")
        espeak_box = QWidget()
        form = QFormLayout(espeak_box)
        form.addRow("Voice:", self.espeak_voice)
        form.addRow("Variant:", self.variant)
        form.addRow(self.use_espeak)

        self.personal = QComboBox()
        self.use_personal = QPushButton("Use this voice")
        self.build_button = QPushButton("Build from recordings…")
        self.build_button.setToolTip("a folder of NAME.wav recordings of the person, each with "
                                     "NAME.txt holding the words spoken")
        personal_box = QWidget()
        pl = QVBoxLayout(personal_box)
        pl.addWidget(self.personal)
        row = QHBoxLayout()
        row.addWidget(self.use_personal)
        row.addWidget(self.build_button)
        pl.addLayout(row)

        self.sentence = QLineEdit(SAMPLE)
        self.say_espeak = QPushButton("Say (eSpeak)")
        self.say_character = QPushButton("Say (character)")
        self.note = QLabel()
        say_box = QWidget()
        sl = QVBoxLayout(say_box)
        sl.addWidget(self.sentence)
        row = QHBoxLayout()
        row.addWidget(QLabel("Rate"))
        row.addWidget(self.rate)
        row.addWidget(QLabel("Pitch"))
        row.addWidget(self.pitch)
        sl.addLayout(row)
        row = QHBoxLayout()
        row.addWidget(self.say_character)
        row.addWidget(self.say_espeak)
        sl.addLayout(row)
        sl.addWidget(self.note)

        self.story_button = QPushButton("Play the story with this character")
        self.story_button.setToolTip("the timeline, the preview and the export use this "
                                     "character's photo, FTFs and voice")
        layout = QVBoxLayout(self)
        # the three ways to set or hear the voice as tabs: the panel stays about eight rows tall,
        # so it fits its dock without squeezing its boxes (a QScrollArea here made the feature
        # editor's view resize without end)
        self.tabs = QTabWidget()
        self.tabs.addTab(espeak_box, "eSpeak NG")
        self.tabs.addTab(personal_box, "Personalized")
        self.tabs.setTabToolTip(1, "the person's own voice, built from recordings")
        self.tabs.addTab(say_box, "Audition")
        top = QFormLayout()
        top.addRow("Character:", self.character)
        top.addRow("Speaks with:", self.current)
        layout.addLayout(top)
        layout.addWidget(self.story_button)
        layout.addWidget(self.tabs)
        layout.addStretch(1)

        self.character.currentIndexChanged.connect(self.show_character)
        self.use_espeak.clicked.connect(lambda: self.set_voice(self.espeak_choice()))
        self.use_personal.clicked.connect(
            lambda: self.personal.currentData() and self.set_voice(self.personal.currentData()))
        self.build_button.clicked.connect(self.ask_build)
        self.story_button.clicked.connect(self.use_in_story)
        self.say_character.clicked.connect(lambda: self.say(self.current_spec()))
        self.say_espeak.clicked.connect(lambda: self.say(self.espeak_choice()))
        self._espeak_filled = False
        window.project_changed.connect(self._project_changed)
        self._project_changed(window.project)

    # ---- the project ---------------------------------------------------------------------------
    @property
    def project(self):
        return self.window_.project

    def _project_changed(self, project) -> None:
        project.events.characters.connect(self.refresh)
        project.events.characters.connect(self._voice_changed)
        self.refresh()

    def _fill_espeak(self) -> None:
        """The eSpeak lists, on first show (loading libespeak-ng takes a moment)."""
        if self._espeak_filled:
            return
        from core.speech.espeak import list_variants, list_voices
        for v in list_voices():     # by its first language where it has one: "en-gb", not "en"
            code = v.languages[0] if v.languages else v.name
            self.espeak_voice.addItem(f"{code} — {v.title.replace('_', ' ')}", code)
        self.variant.addItem(NO_VARIANT, "")
        for name in list_variants():
            self.variant.addItem(name, name)
        self._espeak_filled = True

    def showEvent(self, event) -> None:
        self._fill_espeak()
        super().showEvent(event)

    def refresh(self, *_args) -> None:
        chosen = self.character.currentText()
        self.character.blockSignals(True)
        self.character.clear()
        for ref in self.project.characters:
            self.character.addItem(ref.name, ref)
        index = self.character.findText(chosen)
        self.character.setCurrentIndex(index if index >= 0 else self.character.count() - 1)
        self.character.blockSignals(False)
        self.show_character()

    def ref(self):
        return self.character.currentData()

    def select(self, name: str) -> None:
        self.character.setCurrentIndex(self.character.findText(name))

    def current_spec(self) -> str | None:
        ref = self.ref()
        return character_voice(self.project, ref) if ref is not None else None

    def show_character(self, *_args) -> None:
        ref = self.ref()
        has = ref is not None
        for w in (self.use_espeak, self.use_personal, self.build_button, self.say_character,
                  self.story_button):
            w.setEnabled(has)
        self.personal.clear()
        if not has:
            self.current.setText("no character yet: make one in Model image sets")
            return
        try:
            spec = character_voice(self.project, ref)
            voices = personal_voices(self.project, ref)
        except ShowFaceError as exc:
            self.current.setText(str(exc).splitlines()[0])
            return
        self.current.setText(spec)
        for v in voices:
            self.personal.addItem(v.partition("/")[2], v)
        if spec in voices:
            self.personal.setCurrentIndex(voices.index(spec))
        if spec.startswith("espeak"):
            self._fill_espeak()
            name, _, variant = spec.partition(":")[2].partition("+")
            i = self.espeak_voice.findData(name or "en-us")
            if i >= 0:
                self.espeak_voice.setCurrentIndex(i)
            self.variant.setCurrentIndex(max(0, self.variant.findData(variant)))

    def espeak_choice(self) -> str:
        self._fill_espeak()
        return espeak_spec(self.espeak_voice.currentData() or "en-us", self.variant.currentData())

    # ---- changing the voice --------------------------------------------------------------------
    def set_voice(self, spec: str) -> bool:
        """Give the selected character the voice `spec` (undoable); False with a message if the
        voice cannot be loaded (nothing changes then)."""
        ref = self.ref()
        if ref is None:
            return False
        try:
            check_voice(self.project, ref, spec)
            command = SetCharacterVoice(self.project, ref, spec)
        except ShowFaceError as exc:
            self.window_.show_error(exc, "Cannot use this voice")
            return False
        if command.old == spec:
            self.window_.status(f"{ref.name} already speaks with {spec}")
            return True
        self.window_.push(command)
        self.window_.status(f"{ref.name} now speaks with {spec}")
        return True

    def _voice_changed(self, name: str) -> None:
        """A character's voice changed (also by undo): the open story follows."""
        ref = next((r for r in self.project.characters if r.name == name), None)
        story = getattr(self.window_, "story", None)
        if ref is None or story is None:
            return
        from studio.voice.story_voice import refresh_story_voice
        try:
            refresh_story_voice(story.session, character_path(self.project, ref))
        except ShowFaceError as exc:
            self.window_.show_error(exc, "The story cannot use the new voice")

    def use_in_story(self) -> bool:
        """The open story is played by the selected character (photo, FTFs and voice)."""
        ref, story = self.ref(), getattr(self.window_, "story", None)
        if ref is None or story is None:
            return False
        from core.character import load_character
        from studio.voice.story_voice import use_character
        try:
            use_character(story.session, load_character(character_path(self.project, ref)))
        except ShowFaceError as exc:
            self.window_.show_error(exc, "Cannot play the story with this character")
            return False
        self.window_.status(f"the story is played by {ref.name}")
        return True

    # ---- building a personalized voice ---------------------------------------------------------
    def ask_build(self) -> None:
        folder = self.window_.ask_folder("Folder of recordings (NAME.wav + NAME.txt)")
        if folder:
            self.build_from(folder)

    def build_from(self, folder: str | Path) -> int | None:
        """Read the recordings (bad input: a message naming the file, nothing changes), build the
        voice on the task runner, then store it and give it to the character; the task id."""
        from core.speech.diphone.recordings import wav_recordings
        ref, project = self.ref(), self.project
        if ref is None:
            self.window_.status("make a character first")
            return None
        if project.folder is None:
            self.window_.show_error("save the project first: the voice is stored in its folder")
            return None
        try:
            recordings = wav_recordings(folder)
        except ShowFaceError as exc:
            self.window_.show_error(exc, "Cannot build a voice from this folder")
            return None
        name = Path(folder).name or "voice"

        def done(bank) -> None:
            if project is not self.project:
                return
            try:
                spec = store_personal_voice(project, ref, bank, name)
            except ShowFaceError as exc:
                self.window_.show_error(exc)
                return
            self.last_report = bank.report
            if self.set_voice(spec):
                self.window_.status(f"{ref.name} speaks with the voice built from {name}: "
                                    f"{bank.report.summary()}", 15000)
            self.show_character()

        return self.window_.runner.run(
            f"building voice {name} from {len(recordings)} recording(s)", build_voice,
            recordings, name, on_done=done,
            on_error=lambda msg: self.window_.show_error(msg, "Cannot build the voice"))

    # ---- audition ------------------------------------------------------------------------------
    def say(self, spec: str | None) -> int | None:
        ref = self.ref()
        if not spec:
            return None
        text = self.sentence.text().strip() or SAMPLE
        base = character_path(self.project, ref) if ref is not None else None
        return self.window_.runner.run(f"saying with {spec}", say, spec, base, text,
                                       self.rate.value(), self.pitch.value(),
                                       on_done=self._play,
                                       on_error=lambda msg: self.window_.show_error(msg))

    def _play(self, utterance) -> None:
        from core.sound import sound_available, sounddevice_module
        self.last_utterance = utterance
        ok, why = sound_available()
        spoken = f"{utterance.duration_ms / 1000:.2f} s, {len(utterance.phonemes)} phonemes"
        if not ok:
            self.note.setText(f"{spoken} — silent: {why}")
            return
        try:
            sounddevice_module().play(utterance.audio, utterance.sample_rate)
            self.note.setText(f"playing: {spoken}")
        except Exception as exc:  # a device that fails at play time: say so, go on
            self.note.setText(f"{spoken} — silent: the sound device failed ({exc})")


def install_voice_panel(window):
    """The Voice dock in the main window (called from MainWindow.__init__)."""
    from PySide6.QtCore import Qt
    panel = VoicePanel(window)
    window.voice_panel = panel
    window.voice_dock = window.add_dock(panel, "Voice", Qt.DockWidgetArea.LeftDockWidgetArea)
    window.tabifyDockWidget(window.images_dock, window.voice_dock)
    window.images_dock.raise_()
    return panel
