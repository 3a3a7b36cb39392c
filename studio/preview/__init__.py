"""The live preview: frames of the story at the playhead, playing with sound, events to press."""
