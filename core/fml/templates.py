"""Templates and behaviours (thesis §3.3): a `behaviour` recalls a `template`, its attributes
substituting `{name}` placeholders in the template's attribute values and talk texts.

A behaviour plays like a `seq` of the template's children; `expand` returns that seq, a fresh
copy, so the document itself is never changed by resolving it.
"""
from __future__ import annotations

import copy
import re

from core.errors import ShowFaceError
from core.fml import model as m

PLACEHOLDER = re.compile(r"\{([A-Za-z_][\w\-]*)\}")


def placeholders(template: m.Template) -> set[str]:
    """The parameter names a template uses."""
    found: set[str] = set()
    stack: list[m.Node] = list(template.children)
    while stack:
        node = stack.pop()
        for value in node.attributes().values():
            found.update(PLACEHOLDER.findall(value))
        if isinstance(node, m.Talk):
            found.update(PLACEHOLDER.findall(node.text))
        stack.extend(getattr(node, "children", []))
    return found


def clone(node: m.Node) -> m.Node:
    """A copy of a subtree (faster than deepcopy; attribute values are immutable strings)."""
    new = copy.copy(node)
    if hasattr(node, "children"):
        new.children = [clone(c) for c in node.children]
    if isinstance(node, m.Behaviour):
        new.params = dict(node.params)
    return new


def substitute(text: str, params: dict[str, str]) -> str:
    return PLACEHOLDER.sub(lambda mt: params.get(mt.group(1), mt.group(0)), text)


def expand(behaviour: m.Behaviour, templates: dict[str, m.Template]) -> m.Seq:
    """The template's children, parameters substituted, as one seq placed where the behaviour is."""
    template = templates.get(behaviour.name)
    if template is None:
        raise ShowFaceError(f"behaviour names no template {behaviour.name!r}",
                            line=behaviour.line, col=behaviour.col)
    children = [clone(c) for c in template.children]
    stack: list[m.Node] = list(children)
    while stack:
        node = stack.pop()
        node._substituted = set()   # which attributes came from parameters (checks use this)
        for name in node.ATTRS:
            value = getattr(node, name)
            if value is not None and PLACEHOLDER.search(value):
                node._substituted.add(name)
                setattr(node, name, substitute(value, behaviour.params))
        if isinstance(node, m.Behaviour):
            node.params = {k: substitute(v, behaviour.params) for k, v in node.params.items()}
        if isinstance(node, m.Talk):
            node.text = substitute(node.text, behaviour.params)
        stack.extend(getattr(node, "children", []))
    return m.Seq(children=children, ev_val=behaviour.ev_val, line=behaviour.line, col=behaviour.col)


def template_cycle(templates: dict[str, m.Template]) -> list[m.Behaviour] | None:
    """A chain of behaviours that recalls its own template, or None."""
    def behaviours(node: m.Node):
        for child in getattr(node, "children", []):
            if isinstance(child, m.Behaviour):
                yield child
            yield from behaviours(child)

    state: dict[str, int] = {}   # 1 = on the path, 2 = done

    def visit(name: str, path: list[m.Behaviour]) -> list[m.Behaviour] | None:
        state[name] = 1
        for b in behaviours(templates[name]):
            if b.name not in templates:
                continue
            if state.get(b.name) == 1:
                return path + [b]
            if state.get(b.name) is None:
                found = visit(b.name, path + [b])
                if found:
                    return found
        state[name] = 2
        return None

    for name in templates:
        if state.get(name) is None:
            found = visit(name, [])
            if found:
                return found
    return None
