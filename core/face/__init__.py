"""FIX: feature-based image transformations (thesis chapter 4)."""
