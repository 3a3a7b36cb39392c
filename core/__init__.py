"""ShowFace core: the headless system (FML, FIX, speech, the player). Never imports Qt."""

__version__ = "0.1.0"
