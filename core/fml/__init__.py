"""FML 1.0, the Face Modeling Language (thesis chapter 3)."""
