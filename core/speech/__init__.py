"""Speech (thesis §5.2): text to phonemes and audio, personalized diphone voices, lip-sync."""
