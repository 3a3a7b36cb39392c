"""The personalized diphone voice (thesis §5.2): align a transcript to a recording (align.py),
cut and normalize a diphone bank (bank.py, pitch.py), join diphones by optimal coupling
(coupling.py), speak (voice.py: `DiphoneVoice`), and measure likeness to the speaker
(evaluate.py). Missing diphones fall back by phoneme class (classes.py)."""
