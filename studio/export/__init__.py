"""The export dialog: MP4, WAV, PNG sequence, .fap and FML, with size, frame rate, progress."""
