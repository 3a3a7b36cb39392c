"""A character bundle: base photo(s), features, in-mouth image, FTF library and voice."""
from core.character.bundle import Character, load_character, resolve_character_folder

__all__ = ["Character", "load_character", "resolve_character_folder"]
