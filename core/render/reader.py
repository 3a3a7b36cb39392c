"""The script reader: where a story comes from — a file, a text stream, stdin, or a document
already in memory (the studio's, edited live). Always gives a core.fml Document."""
from __future__ import annotations

import io
import sys
from pathlib import Path

from core.errors import ShowFaceError
from core.render import parts


class FileReader:
    def __init__(self, path: str | Path):
        self.path = Path(path)

    def read(self):
        if not self.path.is_file():
            raise ShowFaceError("story file not found", file=self.path)
        return parts.load_fml(self.path)


class StreamReader:
    """Any text stream (an open file, a socket's makefile(), sys.stdin)."""

    def __init__(self, stream: io.TextIOBase, name: str = "<stream>"):
        self.stream, self.name = stream, name

    def read(self):
        return parts.parse_fml(self.stream.read(), source=self.name)


class TextReader:
    def __init__(self, text: str, name: str = "<text>"):
        self.text, self.name = text, name

    def read(self):
        return parts.parse_fml(self.text, source=self.name)


class DocumentReader:
    """A document in memory: read() gives the live object, so edits show at the next frame."""

    def __init__(self, document):
        self.document = document

    def read(self):
        return self.document


def reader_for(source) -> "FileReader | StreamReader | TextReader | DocumentReader":
    """A path, "-" (stdin), FML text (starts with '<'), a text stream, or a Document."""
    if isinstance(source, (FileReader, StreamReader, TextReader, DocumentReader)):
        return source
    if isinstance(source, Path):
        return FileReader(source)
    if isinstance(source, str):
        if source == "-":
            return StreamReader(sys.stdin, "<stdin>")
        if source.lstrip().startswith("<"):
            return TextReader(source)
        return FileReader(source)
    if hasattr(source, "read") and callable(source.read):
        return StreamReader(source, getattr(source, "name", "<stream>"))
    return DocumentReader(source)
