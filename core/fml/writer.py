"""Writing a Document back to FML text (round-trips with the parser) and saving it atomically.

A parsed document is written back the way its author wrote it: every element whose attributes,
text and children are as they were parsed is copied from the source text verbatim, comments,
line breaks and attribute order included; an element that changed gets a fresh start tag but
keeps the comments and white space before it and before its end tag; only new nodes are
written in the plain form (two spaces a level, talk texts on their tag's line). A comment
goes with the node it precedes (a node deleted takes it along) or stays at the end of its
container. A node moved to another depth keeps its comments, laid out at its new indentation.
"""
from __future__ import annotations

import re
from pathlib import Path

from lxml import etree

from core.atomic import write_bytes_atomic
from core.fml import model as m

INDENT = "  "
_TOKEN = re.compile(r"""<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|</([A-Za-z_][\w.\-:]*)\s*>"""
                    r"""|<([A-Za-z_][\w.\-:]*)(?:[^>"']|"[^"]*"|'[^']*')*>""", re.S)
_COMMENT = re.compile(r"<!--.*?-->", re.S)
_DECLARATION = re.compile(r"^\s*<\?xml[^>]*\?>\s*")
_ATTRIBUTE = re.compile(r"""(\s+)([A-Za-z_][\w.\-:]*)(\s*=\s*)("[^"]*"|'[^']*')""")
_ESCAPES = {"&": "&amp;", "<": "&lt;", ">": "&gt;", "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"}


def to_element(node: m.Node | m.Document) -> etree._Element:
    if isinstance(node, m.Document):
        el = etree.Element("fml")
        for part in (node.model, node.story):
            el.append(to_element(part))
        return el
    el = etree.Element(node.TAG)
    for name, value in node.attributes().items():
        el.set(name, value)
    if isinstance(node, m.Talk):
        el.text = node.text
    for child in getattr(node, "children", []):
        el.append(to_element(child))
    return el


class _Source:
    """One parsed text: where each element's parts are (offsets in document order, so the n-th
    start tag is the n-th element of the parsed tree) and the parsed elements themselves, which
    say what each node was when it was read."""

    def __init__(self, text: str, index: dict):
        self.text = text
        self.elements = list(index)            # lxml elements in document order
        self.index = index
        n = len(self.elements)
        self.start, self.open_end, self.end = [0] * n, [0] * n, [0] * n
        self.prefix_start, self.tail_start = [0] * n, [None] * n
        self.depth, self.size = [0] * n, [1] * n
        self.ok = self._scan(n)

    def _scan(self, n: int) -> bool:
        stack: list[int] = []
        cursor = [0]                            # where the text before the next child starts
        k = 0
        for mt in _TOKEN.finditer(self.text):
            name = mt.group(2)
            if name:
                if k >= n or self.elements[k].tag != name:
                    return False
                self.start[k], self.open_end[k] = mt.start(), mt.end()
                self.prefix_start[k], self.depth[k] = cursor[-1], len(stack)
                if mt.group(0).endswith("/>"):
                    self.end[k] = cursor[-1] = mt.end()
                else:
                    stack.append(k)
                    cursor.append(mt.end())
                k += 1
            elif mt.group(1):
                if not stack:
                    return False
                i = stack.pop()
                self.tail_start[i] = cursor.pop()
                self.end[i] = cursor[-1] = mt.end()
                self.size[i] = k - i
        return k == n and not stack

    def children(self, i: int) -> list[int]:
        return [self.index[c] for c in self.elements[i]]

    def prefix(self, i: int) -> str:
        return self.text[self.prefix_start[i]:self.start[i]]

    def tail(self, i: int) -> str | None:
        """What lies between the last child (or the start tag) and the end tag; None: `<x/>`."""
        if self.tail_start[i] is None:
            return None
        close = self.text.rindex("</", 0, self.end[i])
        return self.text[self.tail_start[i]:close]


def _source(smap) -> _Source | None:
    """The _Source of a parser's SourceMap (made once, when a document is first written)."""
    src = getattr(smap, "_writer_source", None)
    if src is None:
        index = getattr(smap, "element_index", None)
        if index is None or not getattr(smap, "exact", True):
            return None
        src = _Source(smap.text, index)
        smap._writer_source = src
    return src if src.ok else None


def _reindent(text: str | None, depth: int, last: int | None = None) -> str:
    """The comments in `text`, one a line at `depth`, then the line break before the next tag
    (indented to `last`, default `depth`)."""
    comments = _COMMENT.findall(text or "")
    return "".join(f"\n{INDENT * depth}{c}" for c in comments) + "\n" + INDENT * (
        depth if last is None else last)


def _open_tag(node: m.Node, empty: bool) -> str:
    el = etree.Element(node.TAG)
    for name, value in node.attributes().items():
        el.set(name, value)
    text = etree.tostring(el, encoding="unicode")
    return text if empty else text[:-2] + ">"


def _escape(value: str, quote: str | None = None) -> str:
    out = "".join(_ESCAPES.get(c, c) for c in value) if quote else (
        value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;"))
    return out.replace(quote, "&quot;" if quote == '"' else "&apos;") if quote else out


def _patched_tag(tag: str, old: dict, new: dict, empty: bool) -> str:
    """The author's start tag `tag` (attributes `old`) with the attributes `new`: unchanged ones
    as written (order, quotes, line breaks), changed values in their quotes, removed ones gone,
    added ones at the end; `<x/>` or `<x>` as `empty` says."""
    def one(mt: re.Match) -> str:
        name = mt.group(2)
        if name not in new:
            return ""
        if new[name] == old.get(name):
            return mt.group(0)
        quote = mt.group(4)[0]
        return f"{mt.group(1)}{name}{mt.group(3)}{quote}{_escape(new[name], quote)}{quote}"
    body = tag[:-2] if tag.endswith("/>") else tag[:-1]
    body = _ATTRIBUTE.sub(one, body)
    added = "".join(f' {k}="{_escape(v, chr(34))}"' for k, v in new.items() if k not in old)
    if added:
        body = body.rstrip() + added
    if empty:
        return body.rstrip() + "/>"
    return body.rstrip() + ">" if tag.endswith("/>") else body + ">"


class _Writer:
    def __init__(self):
        self.claimed: dict[int, set[int]] = {}     # id(source) -> elements already written
        self.sources: dict[int, _Source] = {}
        self._same: dict[int, bool] = {}
        self._sourced: dict[int, bool] = {}

    # ---- where a node came from --------------------------------------------------------------
    def origin(self, node) -> tuple[_Source, int] | None:
        where = getattr(node, "_where", None)
        if where is None:
            return None
        src = _source(where.smap)
        if src is None or not 0 <= where.index < len(src.elements):
            return None
        if where.index in self.claimed.get(id(src), ()):
            return None                # a copy of a node written already (split, duplicate)
        self.sources[id(src)] = src
        return src, where.index

    def claim(self, src: _Source, i: int, count: int) -> None:
        self.claimed.setdefault(id(src), set()).update(range(i, i + count))

    def same(self, node, src: _Source, i: int, depth: int) -> bool:
        """Is `node` (from element i) at `depth` with its whole subtree exactly as parsed?"""
        key = id(node)
        if key not in self._same:
            self._same[key] = self._compare(node, src, i, depth)
        return self._same[key]

    def _compare(self, node, src: _Source, i: int, depth: int) -> bool:
        el = src.elements[i]
        if src.depth[i] != depth or el.tag != node.TAG or node.attributes() != dict(el.attrib):
            return False
        if isinstance(node, m.Talk):
            return node.text == " ".join((el.text or "").split())
        kids, el_kids = getattr(node, "children", []), src.children(i)
        if len(kids) != len(el_kids):
            return False
        for child, ci in zip(kids, el_kids):
            found = self.origin(child)
            if found is None or found[0] is not src or found[1] != ci:
                return False
            if not self.same(child, src, ci, depth + 1):
                return False
        return True

    def sourced(self, node) -> bool:
        """Does `node` or anything inside it come from a parsed text?"""
        key = id(node)
        if key not in self._sourced:
            self._sourced[key] = getattr(node, "_where", None) is not None or any(
                self.sourced(c) for c in getattr(node, "children", []))
        return self._sourced[key]

    # ---- writing ----------------------------------------------------------------------------
    def prefix(self, node, depth: int) -> str:
        found = self.origin(node)
        if found is None:
            return "\n" + INDENT * depth
        src, i = found
        text = src.prefix(i)
        return text if src.depth[i] == depth else _reindent(text, depth)

    def node(self, node, depth: int, out: list[str]) -> None:
        found = self.origin(node)
        if found is None:
            if not hasattr(node, "children") or not self.sourced(node):
                el = to_element(node)
                etree.indent(el, space=INDENT, level=depth)
                out.append(etree.tostring(el, encoding="unicode", with_tail=False))
            else:                      # new container around nodes that were parsed (a wrap)
                self.content(node, depth, out, None, _open_tag(node, False))
            return
        src, i = found
        if self.same(node, src, i, depth):
            self.claim(src, i, src.size[i])
            out.append(src.text[src.start[i]:src.end[i]])
            return
        self.claim(src, i, 1)
        tail = src.tail(i)
        kids = getattr(node, "children", None)
        if isinstance(node, m.Talk):
            el = src.elements[i]
            same_text = tail is not None and node.text == " ".join((el.text or "").split())
            inner = src.text[src.open_end[i]:src.text.rindex("</", 0, src.end[i])] if same_text \
                else _escape(node.text or "")
            out.append(self.tag(node, src, i, False) + inner + "</talk>")
            return
        if kids is None:
            if not _COMMENT.search(tail or ""):
                out.append(self.tag(node, src, i, True))
            else:                      # an empty element with comments inside it
                out.append(self.tag(node, src, i, False) + tail + f"</{node.TAG}>")
            return
        self.content(node, depth, out, (src, i), self.tag(node, src, i, False))

    @staticmethod
    def tag(node, src: _Source, i: int, empty: bool) -> str:
        """Element i's start tag as the author wrote it, with node's attributes now."""
        return _patched_tag(src.text[src.start[i]:src.open_end[i]], dict(src.elements[i].attrib),
                            node.attributes(), empty)

    def content(self, node, depth: int, out: list[str], found, open_tag: str) -> None:
        """A container's start tag, its children with what precedes each, its end tag."""
        src, i = found if found else (None, None)
        tail = src.tail(i) if src is not None else None
        if not node.children and not _COMMENT.search(tail or ""):
            out.append(self.tag(node, src, i, True) if src is not None else _open_tag(node, True))
            return
        out.append(open_tag)
        for child in node.children:
            out.append(self.prefix(child, depth + 1))
            self.node(child, depth + 1, out)
        had_children = src is not None and src.tail_start[i] != src.open_end[i]
        if tail is not None and src.depth[i] == depth and had_children:
            out.append(tail)           # the author's comments and line break before the end tag
        else:
            out.append(_reindent(tail, depth + 1, depth))
        out.append(f"</{node.TAG}>")

    def document(self, doc: m.Document) -> str:
        base = None
        for part in (doc.story, doc.model):
            where = getattr(part, "_where", None)
            src = _source(where.smap) if where is not None else None
            if src is not None and src.elements and src.elements[0].tag == "fml":
                base = src
                break
        if base is None and not self.sourced(doc.model) and not self.sourced(doc.story):
            root = to_element(doc)
            etree.indent(root, space=INDENT)
            return etree.tostring(root, encoding="unicode") + "\n"
        out: list[str] = []
        if base is not None:
            # the declaration is save()'s to write; a byte order mark would stray into the text
            out.append(_DECLARATION.sub("", base.text[:base.start[0]].lstrip("\ufeff")))
            out.append(base.text[base.start[0]:base.open_end[0]] if base.tail_start[0] is not None
                       else "<fml>")
        else:
            out.append("<fml>")
        for part in (doc.model, doc.story):
            out.append(self.prefix(part, 1))
            self.node(part, 1, out)
        tail = base.tail(0) if base is not None else None
        out.append(tail if tail is not None and base.tail_start[0] != base.open_end[0] else "\n")
        out.append("</fml>")
        epilogue = base.text[base.end[0]:] if base is not None else ""
        out.append(epilogue if epilogue.endswith("\n") else epilogue + "\n")
        return "".join(out)


def adopt_source(doc: m.Document, other: m.Document) -> None:
    """Write `doc` from now on the way `other` (parsed from a new text, equal to it as a model)
    is written: its comments and layout, while doc keeps its nodes (and what refers to them)."""
    if other.model != doc.model or other.story != doc.story:
        raise ValueError("adopt_source needs two documents equal as models")
    for mine, theirs in zip(doc.walk(), other.walk()):
        where = getattr(theirs, "_where", None)
        if where is not None:
            mine._where = where
        elif hasattr(mine, "_where"):
            del mine._where


def dumps(doc: m.Document) -> str:
    """FML text: a parsed document as its author wrote it where nothing changed (comments and
    layout kept), new parts indented two spaces per level, talk texts on their tag's line."""
    return _Writer().document(doc)


def save(doc: m.Document, path: str | Path) -> None:
    """Write atomically (a crash never leaves half a story under the name)."""
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + dumps(doc)
    write_bytes_atomic(path, text.encode("utf-8"))
