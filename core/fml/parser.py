"""Reading FML text into a Document: secure lxml parsing, the schema, then the semantic checks.

Security: a document type declaration is refused before lxml sees the text, so no external
entity is ever fetched and no entity is ever expanded (billion laughs); the lxml parser is
configured to refuse them as well (no entity resolution, no network, no DTD, no huge trees).
Every problem is reported as `FILE:LINE:COL: message`.
"""
from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from lxml import etree

from core.errors import Problem, ShowFaceError, ValidationError
from core.fml import model as m
from core.fml.source_map import SourceMap, Where

SCHEMA_PATH = Path(__file__).with_name("fml.rng")
MAX_BYTES = 50 * 1024 * 1024
MAX_DEPTH = 64          # nested elements; deeper stories are refused (lxml's own limit is 256)
_DECL_ENCODING = re.compile(r"""^(\s*<\?xml[^>]*?)\sencoding\s*=\s*("[^"]*"|'[^']*')""")
_DTD = re.compile(r"<!(DOCTYPE|ENTITY)")
_COMMENT = re.compile(r"<!--.*?-->", re.S)


def secure_parser() -> etree.XMLParser:
    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                           dtd_validation=False, huge_tree=False, remove_comments=True,
                           remove_pis=True)


@lru_cache(maxsize=1)
def schema() -> etree.RelaxNG:
    return etree.RelaxNG(etree.parse(str(SCHEMA_PATH), secure_parser()))


def parse(text: str | bytes, source: str | Path | None = None) -> m.Document:
    """Parse and validate FML text; raises ValidationError listing every problem found."""
    file = str(source) if source is not None else "<string>"
    exact = True            # the text is the document's characters (the writer copies from it)
    if isinstance(text, bytes):
        data = text
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            text = _declared_decode(data)
            if text is None:
                text, exact = data.decode("utf-8", errors="replace"), False
    else:
        data = _DECL_ENCODING.sub(r"\1", text, count=1).encode("utf-8")
    if len(data) > MAX_BYTES:
        raise ShowFaceError(f"FML document is larger than {MAX_BYTES // 2**20} MB", file=file)
    smap = SourceMap(text)
    _refuse_dtd(text, smap, file)
    try:
        root = etree.fromstring(data, secure_parser())
    except etree.XMLSyntaxError as exc:
        raise ValidationError(_syntax_problems(exc, file), file=file) from None
    builder = _Builder(smap, file)
    doc = builder.document(root)
    # what the writer needs to give back the author's text (comments, layout) where nothing changed
    smap.element_index, smap.exact = builder.index, exact
    doc.source = None if source is None else str(source)
    if not builder.problems and not schema().validate(root.getroottree()):
        # the builder checks the same structure with better messages; this is the safety net
        for entry in schema().error_log:
            builder.problems.append(Problem(f"schema: {entry.message}", file, entry.line or None,
                                            entry.column or None))
    if not builder.problems:
        from core.fml.checks import check
        try:
            builder.problems.extend(check(doc, file))
        except RecursionError:
            builder.problems.append(Problem("templates recall templates too deeply to check; "
                                            "flatten them", file, doc.line, doc.col))
    if builder.problems:
        raise ValidationError(builder.problems, file=file)
    return doc


def _declared_decode(data: bytes) -> str | None:
    """The text in the encoding its declaration names (latin-1…), or None."""
    found = re.match(rb"""\s*<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._\-]+)["']""", data)
    try:
        return data.decode(found.group(1).decode("ascii")) if found else None
    except (LookupError, UnicodeDecodeError):
        return None


def load(path: str | Path) -> m.Document:
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ShowFaceError(f"cannot read FML file: {exc.strerror}", file=path,
                            hint="check the path") from None
    return parse(data, source=path)


def _refuse_dtd(text: str, smap: SourceMap, file: str) -> None:
    blanked = _COMMENT.sub(lambda mt: " " * len(mt.group(0)), text)
    found = _DTD.search(blanked)
    if found:
        line, col = smap.position(found.start())
        raise ValidationError([Problem(
            f"<!{found.group(1)}> is not allowed in FML: document type declarations and entities "
            "are refused (they can read files or expand without bound); remove it", file, line, col)],
            file=file)


def _syntax_problems(exc: etree.XMLSyntaxError, file: str) -> list[Problem]:
    # the exception's own position and message: lxml's error_log may hold earlier parses' entries
    line, col = exc.position if exc.position else (exc.lineno, None)
    message = re.sub(r", line \d+, column \d+$", "", exc.msg or "not well-formed")
    return [Problem(f"malformed XML: {message}", file, line or None, col or None)]


class _Builder:
    """Turns the lxml tree into model nodes, reporting structure problems with positions."""

    def __init__(self, smap: SourceMap, file: str):
        self.smap = smap
        self.file = file
        self.problems: list[Problem] = []
        self.index: dict[etree._Element, int] = {}

    def problem(self, message: str, pos: tuple[int, int] | None) -> None:
        line, col = pos if pos else (None, None)
        self.problems.append(Problem(message, self.file, line, col))

    def document(self, root: etree._Element) -> m.Document:
        self.index = {el: i for i, el in enumerate(e for e in root.iter() if isinstance(e.tag, str))}
        pos = self._pos(root)
        doc = m.Document(line=pos[0], col=pos[1])
        if root.tag != "fml":
            self.problem(f"the root element is <{root.tag}>; an FML document starts with <fml>", pos)
            return doc
        self._no_attributes(root)
        self._no_text(root)
        seen: set[str] = set()
        for child in root:
            if child.tag in ("model", "story"):
                if child.tag in seen:
                    self.problem(f"<fml> has a second <{child.tag}>; merge them", self._pos(child))
                seen.add(child.tag)
                node = self.node(child, m.Document)
                if node is not None:
                    setattr(doc, child.tag, node)
            else:
                self.problem(f"unknown element <{child.tag}> in <fml>: expected <model> or <story>",
                             self._pos(child))
        return doc

    def node(self, el: etree._Element, parent_cls: type, depth: int = 2) -> m.Node | None:
        if depth > MAX_DEPTH:
            self.problem(f"elements nest more than {MAX_DEPTH} deep here; flatten the story",
                         self._pos(el))
            return None
        cls = m.ELEMENTS.get(el.tag) if isinstance(el.tag, str) else None
        allowed = m.ALLOWED_CHILDREN.get(parent_cls, (m.Model, m.Story))
        if cls is None or cls not in allowed:
            names = ", ".join(f"<{c.TAG}>" for c in allowed)
            kind = "unknown element" if cls is None else "element"
            self.problem(f"{kind} <{el.tag}> is not allowed in <{parent_cls.TAG}>: expected {names}",
                         self._pos(el))
            return None
        line, col = self._pos(el)
        node = cls(line=line, col=col)
        node._where = Where(self.smap, self.index[el])
        for name, value in el.attrib.items():
            if name in cls.ATTRS:
                setattr(node, name, value)
            elif cls is m.Behaviour and "}" not in name:
                node.params[name] = value
            else:
                known = ", ".join(cls.ATTRS) or "none"
                self.problem(f"unknown attribute {name!r} on <{el.tag}> (allowed: {known})",
                             node._where.attribute(name) or (line, col))
        for name in cls.REQUIRED:
            if el.get(name) is None:
                self.problem(f"<{el.tag}> needs a {name!r} attribute", (line, col))
        if cls is m.Talk:
            for child in el:
                self.problem(f"<talk> holds only the text to speak, not <{child.tag}>", self._pos(child))
            node.text = " ".join((el.text or "").split())
            if not node.text:
                self.problem("<talk> is empty: put the text to speak inside it", (line, col))
            return node
        self._no_text(el)
        if hasattr(node, "children"):
            for child in el:
                sub = self.node(child, cls, depth + 1)
                if sub is not None:
                    node.children.append(sub)
        else:
            for child in el:
                self.problem(f"<{el.tag}> is an empty element; <{child.tag}> is not allowed in it",
                             self._pos(child))
        return node

    def _no_attributes(self, el: etree._Element) -> None:
        for name in el.attrib:
            self.problem(f"unknown attribute {name!r} on <{el.tag}>",
                         self.smap.attribute(self.index[el], name))

    def _no_text(self, el: etree._Element) -> None:
        chunks = [(el.text, el)] + [(c.tail, c) for c in el]
        for chunk, where in chunks:
            if chunk and chunk.strip():
                self.problem(f"text {chunk.strip()[:30]!r} is not allowed in <{el.tag}>",
                             self._pos(where))
                return

    def _pos(self, el: etree._Element) -> tuple[int, int]:
        return self.smap.element(self.index.get(el, -1)) or (el.sourceline, 1)
