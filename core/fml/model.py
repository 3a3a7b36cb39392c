"""The FML document model: one plain dataclass per element of thesis chapter 3.

Attribute values are kept as the strings the author wrote (`begin="3s"` stays "3s"), as in the
XML DOM the thesis edits (§3.7.3): the writer gives them back unchanged and a template can hold
`{param}` placeholders. Typed values are read when the timeline is resolved. Every node keeps
the line and column of its start tag for error messages; they do not take part in equality.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Callable, ClassVar, Iterator

TIMING = ("begin", "duration", "end")


@dataclass
class Node:
    TAG: ClassVar[str] = ""
    ATTRS: ClassVar[tuple[str, ...]] = ()      # XML attributes, each a str | None field
    REQUIRED: ClassVar[tuple[str, ...]] = ()
    line: int | None = field(default=None, compare=False, repr=False, kw_only=True)
    col: int | None = field(default=None, compare=False, repr=False, kw_only=True)

    def attributes(self) -> dict[str, str]:
        """The attributes as written, in schema order, leaving out those not set."""
        out = {name: getattr(self, name) for name in self.ATTRS if getattr(self, name) is not None}
        if self.TAG == "behaviour":
            out.update(self.params)
        return out

    def where(self) -> str:
        return f"line {self.line}" if self.line else "(new node)"


# ---------------------------------------------------------------- model items (thesis §3.3)

@dataclass
class Img(Node):
    TAG = "img"
    ATTRS = ("src", "type")
    REQUIRED = ("src",)
    src: str | None = None
    type: str | None = None


@dataclass
class Range(Node):
    TAG = "range"
    ATTRS = ("type", "val")
    REQUIRED = ("type", "val")
    type: str | None = None
    val: str | None = None


@dataclass
class Param(Node):
    TAG = "param"
    ATTRS = ("name", "val")
    REQUIRED = ("name", "val")
    name: str | None = None
    val: str | None = None


@dataclass
class Event(Node):
    TAG = "event"
    ATTRS = ("name", "val")
    REQUIRED = ("name",)
    name: str | None = None
    val: str | None = None


@dataclass
class Character(Node):
    TAG = "character"
    ATTRS = ("name",)
    REQUIRED = ("name",)
    name: str | None = None


@dataclass
class Sound(Node):
    TAG = "sound"
    ATTRS = ("src",)
    REQUIRED = ("src",)
    src: str | None = None


# ---------------------------------------------------------------- moves (thesis §3.4.1)

@dataclass
class Move(Node):
    """A primitive move. `ev_val` selects it as a choice of an enclosing `excl`."""

    begin: str | None = None
    duration: str | None = None
    end: str | None = None
    ev_val: str | None = None


@dataclass
class Talk(Move):
    TAG = "talk"
    ATTRS = TIMING + ("ev_val",)
    text: str = ""


@dataclass
class Expr(Move):
    TAG = "expr"
    ATTRS = ("type", "val") + TIMING + ("ev_val",)
    REQUIRED = ("type",)
    type: str | None = None
    val: str | None = None


@dataclass
class Hdmv(Move):
    TAG = "hdmv"
    ATTRS = ("type", "val") + TIMING + ("ev_val",)
    REQUIRED = ("type", "val")
    type: str | None = None
    val: str | None = None


@dataclass
class Fap(Move):
    TAG = "fap"
    ATTRS = ("type", "val") + TIMING + ("ev_val",)
    REQUIRED = ("type", "val")
    type: str | None = None
    val: str | None = None


@dataclass
class Nop(Move):
    TAG = "nop"
    ATTRS = TIMING + ("ev_val",)


# ---------------------------------------------------------------- containers and structure

@dataclass
class Container(Node):
    """A time container (§3.4.1); children are moves, containers and behaviours."""

    children: list[Node] = field(default_factory=list)
    begin: str | None = None
    duration: str | None = None
    end: str | None = None
    repeat: str | None = None
    ev_val: str | None = None


@dataclass
class Seq(Container):
    TAG = "seq"
    ATTRS = TIMING + ("repeat", "ev_val")


@dataclass
class Par(Container):
    TAG = "par"
    ATTRS = TIMING + ("repeat", "ev_val")


@dataclass
class Excl(Container):
    """Plays the one child whose `ev_val` equals event `ev_name` (§3.5)."""

    TAG = "excl"
    ATTRS = TIMING + ("repeat", "ev_name", "ev_val")
    REQUIRED = ("ev_name",)
    ev_name: str | None = None


@dataclass
class Behaviour(Node):
    """Recalls a template; its other attributes substitute `{name}` in the template."""

    TAG = "behaviour"
    ATTRS = ("name", "ev_val")
    REQUIRED = ("name",)
    name: str | None = None
    ev_val: str | None = None
    params: dict[str, str] = field(default_factory=dict)


@dataclass
class Template(Node):
    TAG = "template"
    ATTRS = ("name",)
    REQUIRED = ("name",)
    name: str | None = None
    children: list[Node] = field(default_factory=list)


@dataclass
class Act(Node):
    TAG = "act"
    children: list[Node] = field(default_factory=list)


@dataclass
class Model(Node):
    TAG = "model"
    children: list[Node] = field(default_factory=list)

    def of(self, cls: type) -> list:
        return [c for c in self.children if isinstance(c, cls)]

    @property
    def events(self) -> dict[str, Event]:
        return {e.name: e for e in self.of(Event)}

    @property
    def templates(self) -> dict[str, Template]:
        return {t.name: t for t in self.of(Template)}

    @property
    def params(self) -> dict[str, str | None]:
        return {p.name: p.val for p in self.of(Param)}


@dataclass
class Story(Node):
    TAG = "story"
    children: list[Node] = field(default_factory=list)  # acts


MOVES = (Talk, Expr, Hdmv, Fap, Nop)
CONTAINERS = (Seq, Par, Excl)
MODEL_ITEMS = (Img, Range, Param, Event, Template, Character, Sound)
STORY_ITEMS = MOVES + CONTAINERS + (Behaviour,)   # what may sit in an act, container or template
ELEMENTS: dict[str, type[Node]] = {c.TAG: c for c in MODEL_ITEMS + STORY_ITEMS + (Act, Model, Story)}

# Which element may hold which: the parser, the schema and the edit commands agree on this.
ALLOWED_CHILDREN: dict[type, tuple[type, ...]] = {
    Model: MODEL_ITEMS, Story: (Act,), Act: STORY_ITEMS, Template: STORY_ITEMS,
    Seq: STORY_ITEMS, Par: STORY_ITEMS, Excl: STORY_ITEMS,
}

Listener = Callable[["Document", str], None]


@dataclass
class Document:
    """An FML document: `<fml>` with its model and story.

    `revision` counts edits; listeners (plain callables `(document, what)`) hear about each, so a
    player or the studio can re-resolve the timeline when the document changes while playing.
    """

    model: Model = field(default_factory=Model)
    story: Story = field(default_factory=Story)
    source: str | None = field(default=None, compare=False)
    line: int | None = field(default=None, compare=False, repr=False)
    col: int | None = field(default=None, compare=False, repr=False)
    revision: int = field(default=0, compare=False, repr=False)
    _listeners: list[Listener] = field(default_factory=list, compare=False, repr=False)

    TAG: ClassVar[str] = "fml"
    children = property(lambda self: [self.model, self.story])

    @property
    def fps(self) -> float | None:
        """The story's frame rate from <param name="fps">, or None."""
        text = self.model.params.get("fps")
        try:
            return float(text) if text is not None else None
        except ValueError:
            return None

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call `listener(document, what)` after every edit; returns the unsubscribe function."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    def changed(self, what: str = "edit") -> None:
        self.revision += 1
        for listener in list(self._listeners):
            listener(self, what)

    def walk(self) -> Iterator[Node]:
        """Every node, depth first in document order."""
        stack: list[Node] = [self.story, self.model]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(getattr(node, "children", [])))

    def parent_of(self, target: Node) -> Node | Document | None:
        if target is self.model or target is self.story:
            return self
        for node in self.walk():
            if any(child is target for child in getattr(node, "children", [])):
                return node
        return None


def attr_fields(cls: type[Node]) -> list[str]:
    names = {f.name for f in fields(cls)}
    return [a for a in cls.ATTRS if a in names]
