"""Semantic checks after the schema: values, events, templates. Each problem has a position.

Values inside a template that hold `{param}` placeholders are checked where a behaviour expands
the template, at the behaviour's position.
"""
from __future__ import annotations

from core.errors import Problem
from core.fml import model as m
from core.fml import values as v
from core.fml.templates import PLACEHOLDER, expand, placeholders, template_cycle


def _pos(node: m.Node, attr: str | None = None) -> tuple[int | None, int | None]:
    where = getattr(node, "_where", None)
    pos = where.attribute(attr) if attr and where is not None else None
    return pos or (node.line, node.col)


class _Checker:
    def __init__(self, doc: m.Document, file: str | None):
        self.doc = doc
        self.file = file
        self.problems: list[Problem] = []
        self.events = doc.model.events
        self.templates = doc.model.templates
        self.expanded: set = set()

    def add(self, message: str, node: m.Node, attr: str | None = None,
            at: m.Node | None = None) -> None:
        line, col = _pos(at, None) if at is not None else _pos(node, attr)
        self.problems.append(Problem(message, self.file, line, col))

    @staticmethod
    def applies(node: m.Node, attr: str, at: m.Node | None) -> bool:
        """Check a value once: in place unless it holds a placeholder, else where it is filled in."""
        text = getattr(node, attr)
        if text is None:
            return False
        if at is None:
            return not PLACEHOLDER.search(text)
        return attr in getattr(node, "_substituted", ())

    def value(self, node: m.Node, attr: str, reader, at: m.Node | None = None) -> None:
        text = getattr(node, attr)
        if not self.applies(node, attr, at):
            return
        try:
            reader(text)
        except ValueError as exc:
            where = f" (in template {at.name!r})" if at is not None else ""
            self.add(f"<{node.TAG} {attr}>: {exc}{where}", node, attr, at)

    def run(self) -> list[Problem]:
        self.unique(m.Event, "event")
        self.unique(m.Template, "template")
        for node in self.doc.model.children:
            if isinstance(node, m.Range):
                self.value(node, "type", v.range_type)
                self.value(node, "val", lambda t: v.number(t, "range"))
            elif isinstance(node, m.Param) and node.name == "fps":
                self.value(node, "val", _fps)
        cycle = self.cycle = template_cycle(self.templates)
        if cycle:
            names = " -> ".join(b.name for b in cycle)
            self.add(f"recursive templates: behaviour {cycle[-1].name!r} recalls a template "
                     f"that is being expanded ({names})", cycle[-1], "name")
        for template in self.templates.values():
            for child in template.children:
                self.tree(child, None, in_template=True)
        for act in self.doc.story.children:
            for child in act.children:
                self.tree(child, None)
        return self.problems

    def unique(self, cls: type, what: str) -> None:
        seen: set[str] = set()
        for node in self.doc.model.of(cls):
            if node.name in seen:
                self.add(f"a second {what} named {node.name!r}; names must be unique", node, "name")
            seen.add(node.name)

    def tree(self, node: m.Node, at: m.Behaviour | None, depth: int = 0,
             in_template: bool = False) -> None:
        """Check a story node; `at` is the behaviour when checking an expanded template copy."""
        for attr in ("begin", "duration", "end"):
            if attr in node.ATTRS:
                self.value(node, attr, v.clock_ms, at)
        if isinstance(node, m.Expr):
            self.value(node, "type", v.expr_type, at)
            self.value(node, "val", v.expr_val, at)
        elif isinstance(node, m.Hdmv):
            self.value(node, "type", v.head_axis, at)
            self.value(node, "val", v.head_val, at)
        elif isinstance(node, m.Fap):
            self.value(node, "type", v.fap_number, at)
            self.value(node, "val", lambda t: v.number(t, "fap value"), at)
        elif isinstance(node, m.Container):
            self.container(node, at)
        elif isinstance(node, m.Behaviour):
            self.behaviour(node, at, depth, in_template)
        for child in getattr(node, "children", []):
            self.tree(child, at, depth, in_template)

    def container(self, node: m.Container, at: m.Behaviour | None) -> None:
        if self.applies(node, "repeat", at):
            count = v.repeat_count(node.repeat)
            if count is None and node.repeat.strip() not in self.events:
                self.add(f"repeat={node.repeat!r} is neither a number nor a declared event: declare "
                         f'<event name="{node.repeat.strip()}" val="..."/> in the model', node,
                         "repeat", at)
            elif count is not None and (count < 0 or count != int(count)):
                self.add(f"repeat={node.repeat!r}: a numeric repeat is a whole number >= 0 (an "
                         "indefinite loop uses an event whose value is negative)", node, "repeat", at)
        if isinstance(node, m.Excl):
            if self.applies(node, "ev_name", at) and node.ev_name not in self.events:
                self.add(f"<excl ev_name={node.ev_name!r}> names no declared event: add "
                         f'<event name="{node.ev_name}" val="-1"/> to the model', node, "ev_name", at)
            for child in node.children if at is None else ():
                if getattr(child, "ev_val", None) is None:
                    self.add(f"<{child.TAG}> in an <excl> needs an ev_val: the value of event "
                             f"{node.ev_name!r} that selects it", child, None, at)

    def behaviour(self, node: m.Behaviour, at: m.Behaviour | None, depth: int,
                  in_template: bool) -> None:
        template = self.templates.get(node.name)
        if template is None:
            if self.applies(node, "name", at):
                known = ", ".join(sorted(self.templates)) or "none declared"
                self.add(f"behaviour names no template {node.name!r} (templates: {known})", node,
                         "name", at)
            return
        used = placeholders(template)
        for name in node.params if at is None else ():
            if name not in used:
                self.add(f"behaviour {node.name!r}: template has no parameter {name!r} "
                         f"(it uses: {', '.join(sorted(used)) or 'none'})", node, name, at)
        for name in sorted(used - set(node.params)) if at is None else ():
            self.add(f"behaviour {node.name!r} does not give template parameter {name!r}", node,
                     None, at)
        key = (node.name, tuple(sorted(node.params.items())))
        if not in_template and depth < 16 and self.cycle is None and key not in self.expanded:
            # check the template's values as this story behaviour fills them in (once per
            # distinct set of parameters: the same parameters give the same values)
            self.expanded.add(key)
            for child in expand(node, self.templates).children:
                self.tree(child, at or node, depth + 1)


def _fps(text: str) -> float:
    value = v.number(text, "fps")
    if not 1 <= value <= 240:
        raise ValueError(f"fps {text!r} is outside 1..240")
    return value


def check(doc: m.Document, file: str | None = None) -> list[Problem]:
    return _Checker(doc, file).run()
