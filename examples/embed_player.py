"""A bare window that embeds the ShowFace player: python examples/embed_player.py [story.fml]"""
import sys

from PySide6.QtWidgets import QApplication, QPushButton, QVBoxLayout, QWidget

from studio.widgets import PlayerWidget

STORY = """<fml><model><event name="answer" val="-1"/></model><story>
<act><talk>Shall I smile?</talk></act>
<act><excl ev_name="answer"><expr ev_val="1" type="smile" val="90" duration="1500"/>
<talk ev_val="0">Maybe later.</talk></excl></act></story></fml>"""

app = QApplication(sys.argv)
window, layout = QWidget(), QVBoxLayout()
player = PlayerWidget(character="demo", size=320)
yes = QPushButton("Yes, smile", clicked=lambda: player.set_event("answer", 1))
layout.addWidget(player), layout.addWidget(yes), window.setLayout(layout)
player.errorOccurred.connect(print)
player.load(sys.argv[1] if len(sys.argv) > 1 else STORY)
window.show(), player.play()
sys.exit(app.exec())
