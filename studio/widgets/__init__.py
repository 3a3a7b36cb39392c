"""Widgets other applications embed: `from studio.widgets import PlayerWidget`."""
from studio.widgets.player_widget import PlayerWidget

__all__ = ["PlayerWidget"]
