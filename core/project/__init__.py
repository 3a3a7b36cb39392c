"""The studio's project model, headless: see model.py (the document), store.py (files and
recovery), commands.py (undoable structure changes), photos.py, demo.py."""
from core.project.model import CharacterRef, ImageSet, ModelImage, Project

__all__ = ["CharacterRef", "ImageSet", "ModelImage", "Project"]
