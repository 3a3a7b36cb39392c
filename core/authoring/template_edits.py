"""Editing the model's templates (thesis §3.3) without XML: create, rename, delete, fill, make one
from a block of the story, and turn a value into a parameter. Each is one undoable command
(core.fml.edits underneath, so the document's listeners — the timeline, the XML view — follow).

A template is used by behaviours (`<behaviour name="greet" who="you"/>`), whose other
attributes fill the template's `{who}` placeholders: renaming a template renames every
behaviour recalling it, a new parameter is given to every behaviour with the value the template
had, a parameter no part uses any more is taken from them (the checks refuse both a missing and
an unused one), and a template still recalled cannot be deleted.
"""
from __future__ import annotations

import re

from core.authoring.commands import Batch, ReplaceNode
from core.authoring.palette import new_move
from core.commands import Command
from core.errors import ShowFaceError
from core.fml import model as m
from core.fml.edits import AddNode, MoveNode, RemoveNode, SetAttribute, SetTalkText, _index_of
from core.fml.templates import PLACEHOLDER, clone, placeholders, substitute

NAME = re.compile(r"[A-Za-z_][\w\-.]*")
CONTAINER_KINDS = {"seq": m.Seq, "par": m.Par}


def uses(doc: m.Document, name: str) -> list[m.Behaviour]:
    """Every behaviour (in the story or in another template) that recalls template `name`."""
    return [n for n in doc.walk() if isinstance(n, m.Behaviour) and n.name == name]


def template_of(doc: m.Document, node: m.Node) -> m.Template | None:
    """The template `node` is in (or is), else None."""
    while node is not None and not isinstance(node, m.Document):
        if isinstance(node, m.Template):
            return node
        node = doc.parent_of(node)
    return None


def free_name(doc: m.Document, base: str = "template") -> str:
    names = set(doc.model.templates)
    if base not in names:
        return base
    k = 2
    while f"{base}{k}" in names:
        k += 1
    return f"{base}{k}"


def check_name(doc: m.Document, name: str, current: m.Template | None = None) -> str:
    name = (name or "").strip()
    if not NAME.fullmatch(name):
        raise ShowFaceError(f"{name!r} is not a template name",
                            hint="a letter or _ first, then letters, digits, _ - or .")
    other = doc.model.templates.get(name)
    if other is not None and other is not current:
        raise ShowFaceError(f"the model has a template {name!r} already; choose another name")
    return name


def new_template(doc: m.Document, name: str | None = None, kind: str = "par") -> Command:
    """An empty template (holding a par or seq to fill) after the model's other templates."""
    name = check_name(doc, name or free_name(doc))
    template = m.Template(name=name, children=[CONTAINER_KINDS[kind]()])
    last = max((i for i, c in enumerate(doc.model.children) if isinstance(c, m.Template)), default=None)
    command = AddNode(doc, doc.model, template, None if last is None else last + 1)
    command.label = f"new template {name!r}"
    return command


def rename_template(doc: m.Document, template: m.Template, name: str) -> Command | None:
    """Rename the template and every behaviour recalling it (one step)."""
    name = check_name(doc, name, template)
    if name == template.name:
        return None
    commands: list[Command] = [SetName(doc, b, name) for b in uses(doc, template.name)]
    commands.insert(0, SetName(doc, template, name))
    return Batch(f"rename template {template.name!r} to {name!r}", commands)


def delete_template(doc: m.Document, template: m.Template) -> Command:
    used = uses(doc, template.name)
    if used:
        raise ShowFaceError(f"template {template.name!r} is recalled by {len(used)} "
                            f"behaviour{'s' if len(used) > 1 else ''}; delete "
                            f"{'them' if len(used) > 1 else 'it'} from the story first")
    command = RemoveNode(doc, template)
    command.label = f"delete template {template.name!r}"
    return command


def add_part(doc: m.Document, holder: m.Node, kind: str, index: int | None = None) -> Command:
    """A new move (talk, expr, hdmv, fap, nop) or an empty seq/par into a template or a
    container inside one."""
    if template_of(doc, holder) is None:
        raise ShowFaceError("that is not part of a template")
    if isinstance(holder, m.Excl):
        raise ShowFaceError("an excl holds branches chosen by ev_val; add to a branch instead")
    node = CONTAINER_KINDS[kind]() if kind in CONTAINER_KINDS else new_move(kind)
    command = AddNode(doc, holder, node, index)
    command.label = f"add <{node.TAG}> to template {template_of(doc, holder).name!r}"
    return command


class SyncParameters(Command):
    """Give every behaviour of template `name` exactly the parameters the template uses now:
    those no placeholder asks for any more go, new ones get `defaults` (else "50"). Worked
    out when done, after the edit before it in a Batch; undo puts each back."""

    def __init__(self, doc: m.Document, name: str, defaults: dict[str, str] | None = None):
        self.doc, self.name, self.defaults = doc, name, dict(defaults or {})
        self.label = "keep the behaviours' parameters in step"
        self.changes: list[tuple[m.Behaviour, str, str | None, str | None]] = []

    def do(self) -> None:
        template = self.doc.model.templates.get(self.name)
        wanted = placeholders(template) if template is not None else set()
        self.changes = []
        for use in uses(self.doc, self.name):
            # a default that held the old placeholders is filled with this behaviour's values
            added = {p: substitute(self.defaults.get(p, "50"), use.params)
                     for p in sorted(wanted - set(use.params))}
            for p in [p for p in use.params if p not in wanted]:
                self.changes.append((use, p, use.params.pop(p), None))
            for p, value in added.items():
                use.params[p] = value
                self.changes.append((use, p, None, value))

    def undo(self) -> None:
        for use, p, old, _new in reversed(self.changes):
            if old is None:
                use.params.pop(p, None)
            else:
                use.params[p] = old


def in_step(doc: m.Document, node: m.Node, command: Command, attr: str | None = None,
            old: str | None = None, new: str | None = None) -> Command:
    """`command` (an edit of a part of a template) with the behaviours' parameters kept in
    step. A value that becomes just `{p}` gives each behaviour p = the old value."""
    template = template_of(doc, node)
    if template is None or isinstance(node, m.Template):
        return command
    defaults = {}
    for p in PLACEHOLDER.findall(new or ""):
        defaults[p] = old if new == "{" + p + "}" and old else (p if attr == "text" else "50")
    return Batch(command.label, [command, SyncParameters(doc, template.name, defaults)])


def remove_part(doc: m.Document, node: m.Node) -> Command:
    if isinstance(node, m.Template):
        return delete_template(doc, node)
    if template_of(doc, node) is None:
        raise ShowFaceError("that is not part of a template")
    return in_step(doc, node, RemoveNode(doc, node))


def shift_part(doc: m.Document, node: m.Node, step: int) -> Command | None:
    """Move a part one place earlier (step -1) or later (+1) among its siblings."""
    parent = doc.parent_of(node)
    if template_of(doc, node) is None or isinstance(node, m.Template):
        raise ShowFaceError("select a part of a template to move it")
    i = _index_of(parent.children, node) + step
    if not 0 <= i < len(parent.children):
        return None
    command = MoveNode(doc, node, parent, i)
    command.label = f"move <{node.TAG}> {'up' if step < 0 else 'down'} in the template"
    return command


def template_from(doc: m.Document, node: m.Node, name: str | None = None) -> Command:
    """Make a template of a block or group of the story, and put a behaviour recalling it in its
    place (so the story plays as before). Its begin and ev_val stay with the behaviour (a begin
    by a seq around it, as a behaviour has none)."""
    if template_of(doc, node) is not None or not isinstance(node, m.STORY_ITEMS):
        raise ShowFaceError("select a block or group of the story to make a template of it")
    if isinstance(node, m.Behaviour):
        raise ShowFaceError("this is a behaviour already: edit its template instead")
    name = check_name(doc, name or free_name(doc))
    body = clone(node)
    body.begin = body.ev_val = None
    template = m.Template(name=name, children=[body])
    use = m.Behaviour(name=name, ev_val=node.ev_val)
    place: m.Node = m.Seq(begin=node.begin, ev_val=node.ev_val, children=[use]) if node.begin else use
    if node.begin:
        use.ev_val = None
    last = max((i for i, c in enumerate(doc.model.children) if isinstance(c, m.Template)), default=None)
    return Batch(f"make template {name!r}", [
        AddNode(doc, doc.model, template, None if last is None else last + 1),
        ReplaceNode(doc, node, [place])])


class SetName(SetAttribute):
    """A template's or behaviour's name set to one check_name accepted (SetAttribute would ask
    each node for its parents again: quadratic over a long story's behaviours)."""

    def __init__(self, doc: m.Document, node: m.Template | m.Behaviour, name: str):
        self.doc, self.node, self.name, self.value = doc, node, "name", name
        self.old = node.name
        self.label = f"set name on <{node.TAG}>"


class SetParameter(SetAttribute):
    """Set (None: remove) a behaviour's parameter: any text, as the parser reads it (core's
    SetAttribute would check a parameter called begin, end or duration as a time)."""

    def __init__(self, doc: m.Document, behaviour: m.Behaviour, name: str, value: str | None):
        if name in m.Behaviour.ATTRS or not re.fullmatch(r"[A-Za-z_][\w\-]*", name or ""):
            raise ShowFaceError(f"{name!r} is not a parameter name", hint="letters, digits, _ or -")
        self.doc, self.node, self.name, self.value = doc, behaviour, name, value
        self.old = self._get()
        self.label = f"set {name} on <behaviour>" if value is not None else f"remove {name}"


def set_parameter(doc: m.Document, behaviour: m.Behaviour, name: str, value: str | None) -> Command:
    return SetParameter(doc, behaviour, name, value)


def make_parameter(doc: m.Document, node: m.Node, attr: str, param: str) -> Command:
    """Turn `attr` of a template part into `{param}`: every behaviour recalling the template is
    given `param` with the value the part had (so each plays as before and can then differ).
    attr "text" is a talk's text."""
    template = template_of(doc, node)
    if template is None or node is template:
        raise ShowFaceError("select a part of a template to give it a parameter")
    if not re.fullmatch(r"[A-Za-z_][\w\-]*", param or "") or param in m.Behaviour.ATTRS:
        raise ShowFaceError(f"{param!r} is not a parameter name", hint="letters, digits, _ or -")
    value = node.text if attr == "text" else getattr(node, attr, None)
    if value is None:
        raise ShowFaceError(f"<{node.TAG}> has no {attr} to make a parameter of")
    if PLACEHOLDER.fullmatch(value):
        raise ShowFaceError(f"{attr} is the parameter {value} already")
    if param in placeholders(template):
        raise ShowFaceError(f"the template has a parameter {param!r} already; choose another name")
    holder = "{" + param + "}"
    commands: list[Command] = [SetTalkText(doc, node, holder) if attr == "text"
                               else SetAttribute(doc, node, attr, holder)]
    commands += [SetParameter(doc, b, param, value) for b in uses(doc, template.name)]
    return Batch(f"make {attr} a parameter {param!r} of template {template.name!r}", commands)


def part_at(doc: m.Document, path: str) -> tuple[m.Template, m.Node] | None:
    """The template and the part of it that a timeline block from a behaviour plays: `path` is
    the block's (…/behaviour/par/talk, the steps after a behaviour counted in its template)."""
    steps = path.split("/")
    k = next((i for i, step in enumerate(steps) if step.split("[")[0] == "behaviour"), None)
    if k is None:
        return None
    from core.fml.edits import find
    try:
        node = find(doc, "/".join(steps[:k + 1]))
    except ShowFaceError:
        return None
    template = None
    for step in steps[k + 1:]:
        if isinstance(node, m.Behaviour):
            template = doc.model.templates.get(node.name)
            if template is None:
                return None
            node = template
        mt = re.fullmatch(r"([a-z_]+)(?:\[(\d+)\])?", step)
        same = [c for c in getattr(node, "children", []) if mt and c.TAG == mt.group(1)]
        n = int(mt.group(2) or 1) - 1 if mt else -1
        if not 0 <= n < len(same):
            return None
        node = same[n]
    return (template, node) if template is not None else None
