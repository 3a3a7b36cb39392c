"""Writing a Document back to FML text (round-trips with the parser) and saving it atomically."""
from __future__ import annotations

from pathlib import Path

from lxml import etree

from core.atomic import write_bytes_atomic
from core.fml import model as m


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


def dumps(doc: m.Document) -> str:
    """FML text, indented two spaces per level; talk texts stay on their tag's line."""
    root = to_element(doc)
    etree.indent(root, space="  ")
    return etree.tostring(root, encoding="unicode") + "\n"


def save(doc: m.Document, path: str | Path) -> None:
    """Write atomically (a crash never leaves half a story under the name)."""
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + dumps(doc)
    write_bytes_atomic(path, text.encode("utf-8"))
