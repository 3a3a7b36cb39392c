"""Where each element and attribute starts in the source text (line, column; both 1-based).

lxml gives an element only the line where its start tag *ends*; an error message should point
at the `<` of the tag, or at the attribute itself. The start tags are found again by a small
scanner that skips comments, CDATA and processing instructions, so the n-th start tag in the
text is the n-th element of the parsed tree.
"""
from __future__ import annotations

import bisect
import re

_TOKEN = re.compile(r"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|<!|<([A-Za-z_][\w.\-:]*)", re.S)
_START_TAG = re.compile(r"""<(?:[^>"']|"[^"]*"|'[^']*')*>?""")
_ATTR = re.compile(r"""\s([A-Za-z_][\w.\-:]*)\s*=\s*("[^"]*"|'[^']*')""")


class SourceMap:
    def __init__(self, text: str):
        self.text = text
        self._line_starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self.tag_offsets = [m.start() for m in _TOKEN.finditer(text) if m.group(1)]

    def position(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self._line_starts, offset)
        return line, offset - self._line_starts[line - 1] + 1

    def element(self, index: int) -> tuple[int, int] | None:
        """(line, col) of the index-th start tag, or None when the scanner lost track."""
        if 0 <= index < len(self.tag_offsets):
            return self.position(self.tag_offsets[index])
        return None

    def attribute(self, index: int, name: str) -> tuple[int, int] | None:
        """(line, col) of attribute `name` in the index-th start tag."""
        if not 0 <= index < len(self.tag_offsets):
            return None
        start = self.tag_offsets[index]
        end = self._tag_end(start)
        for m in _ATTR.finditer(self.text, start, end):
            if m.group(1) == name:
                return self.position(m.start(1))
        return self.element(index)

    def _tag_end(self, start: int) -> int:
        return _START_TAG.match(self.text, start).end()


class Where:
    """A node's place in its source, looked up only when a message needs it. Copies of a node
    (template expansion) share it rather than copying the whole source map."""

    __slots__ = ("smap", "index")

    def __init__(self, smap: SourceMap, index: int):
        self.smap, self.index = smap, index

    def __deepcopy__(self, memo) -> "Where":
        return self

    def attribute(self, name: str) -> tuple[int, int] | None:
        return self.smap.attribute(self.index, name)
