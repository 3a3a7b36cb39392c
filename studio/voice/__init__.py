"""The Voice dock: a character's eSpeak voice or a personalized diphone voice built from
recordings of the person (studio.voice.voice_panel)."""
