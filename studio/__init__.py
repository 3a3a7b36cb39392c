"""ShowFace Studio: the PySide6 authoring application over `core` (which owns every algorithm)."""
