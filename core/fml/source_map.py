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
        quote = None
        for i in range(start, len(self.text)):
            ch = self.text[i]
            if quote:
                if ch == quote:
                    quote = None
            elif ch in "\"'":
                quote = ch
            elif ch == ">":
                return i + 1
        return len(self.text)
