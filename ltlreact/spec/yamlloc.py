"""Safe YAML loading that remembers where every key and value was written.

PyYAML's safe parser produces the event stream (no tags beyond YAML's core
schema, no Python objects; libyaml's C parser when PyYAML has it, about 4x
faster than the pure-Python one, which is the fallback); :func:`load_located`
composes it into nodes and turns them into plain data and a :class:`Locations`
table mapping each key path to the 1-based line and column of its key and of
its value. Both steps
are loops over an explicit stack, never recursion, and both are bounded
before they do work that grows faster than the text:

- nesting: no collection deeper than ``max_depth`` (default 200) in the text
  or once aliases are expanded; the parser is stopped at the first collection
  past the bound, so its look-ahead stays small;
- aliases: an alias of a collection that is still open (``&a [*a]``) is an
  error, and the expanded document is bounded by ``max_nodes`` so that a
  "billion laughs" file is an error, not a hang;
- integers: at most ``max_int_chars`` characters (default 100) before one is
  converted (Python refuses decimal strings of over 4,300 digits, and YAML
  1.1's base-60 integers ``1:2:3`` cost quadratic time in their length).

Every error is a :class:`~ltlreact.errors.SpecError` with a line and column.

>>> data, locs = load_located("a:\\n  b: [1, 2]\\n", file="x.yaml")
>>> data
{'a': {'b': [1, 2]}}
>>> locs.value(("a", "b", 1)), locs.key(("a", "b"))
((2, 10), (2, 3))
>>> format_path(("queries", 2, "then"))
'queries[2].then'
>>> load_located("a: &x [1, *x]\\n", file="x.yaml")
Traceback (most recent call last):
...
ltlreact.errors.SpecError: x.yaml:1:11: the alias *x refers to a collection that contains it
  hint: an anchor's content cannot include an alias of itself: write the value out
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml
from yaml.events import (
    AliasEvent,
    CollectionStartEvent,
    DocumentEndEvent,
    DocumentStartEvent,
    MappingEndEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
    StreamStartEvent,
)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ltlreact.errors import Location, SpecError

__all__ = ["KeyPath", "Locations", "MAX_DEPTH", "MAX_INT_CHARS", "load_located", "format_path",
           "line_column"]

KeyPath = tuple[str | int, ...]

#: The event parser: libyaml's (``CSafeLoader``) when PyYAML was built with it.
_PARSER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: How deep collections may nest in a YAML file (docs/spec-format.md, "Limits").
MAX_DEPTH = 200
#: How many characters an integer may be written with.
MAX_INT_CHARS = 100


def format_path(path: Sequence[str | int]) -> str:
    r"""Return ``path`` written as ``robots.r1.start`` or ``queries[2].then``.

    A key with characters that do not print (control characters, lone
    surrogates from a ``"\ud800"`` escape) is written with escapes, so an
    error's location can always be printed.

    >>> format_path(("sensors", "b\x1b[2J"))
    'sensors.b\\x1b[2J'
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            text = str(part) if str(part).isprintable() else repr(str(part))[1:-1]
            out += f".{text}" if out else text
    return out


def line_column(text: str, index: int) -> tuple[int, int]:
    """Return the 1-based line and column of character ``index`` of ``text``.

    >>> line_column("ab\\ncd", 4)
    (2, 2)
    """
    index = max(0, min(index, len(text)))
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


@dataclass(frozen=True)
class Locations:
    """Line and column (1-based) of the keys and values of one YAML document."""

    file: str | None
    keys: dict[KeyPath, tuple[int, int]] = field(default_factory=dict)
    values: dict[KeyPath, tuple[int, int]] = field(default_factory=dict)

    def key(self, path: KeyPath) -> tuple[int, int] | None:
        """Return where the key of ``path`` is written (its value's place for list items)."""
        return self.keys.get(path) or self.values.get(path)

    def value(self, path: KeyPath) -> tuple[int, int] | None:
        """Return where the value at ``path`` starts."""
        return self.values.get(path) or self.keys.get(path)

    def nearest(self, path: KeyPath, *, at_key: bool = False) -> tuple[int, int] | None:
        """Return the place of ``path``, or of its longest located prefix."""
        p = tuple(path)
        while True:
            found = self.key(p) if at_key else self.value(p)
            if found is not None or not p:
                return found
            p = p[:-1]
            at_key = True

    def location(self, path: KeyPath, *, at_key: bool = False) -> Location:
        """Return a :class:`~ltlreact.errors.Location` for ``path`` (line 1 if none is known)."""
        where = self.nearest(path, at_key=at_key)
        line, col = where if where is not None else (1, 1)
        return Location(file=self.file, line=line, column=col,
                        path=format_path(path) or None)


_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in
                  ("null", "bool", "int", "float", "str", "map", "seq"))
_INT = "tag:yaml.org,2002:int"


def _mark(node: Any) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _error(file: str | None, at: Node | yaml.Event, path: KeyPath, message: str,
           hint: str) -> SpecError:
    line, col = _mark(at)
    return SpecError(message, hint=hint, location=Location(
        file=file, line=line, column=col, path=format_path(path) or None))


def _too_deep(file: str | None, at: Node | yaml.Event, path: KeyPath, max_depth: int
              ) -> SpecError:
    return _error(file, at, path, f"the document nests collections more than {max_depth} "
                  "deep", "no spec needs that: flatten the lists and mappings here")


class _Composer:
    """Compose PyYAML's event stream into nodes with an explicit stack (no recursion)."""

    def __init__(self, loader: Any, file: str | None, max_depth: int) -> None:
        self.loader = loader
        self.file = file
        self.max_depth = max_depth
        self.anchors: dict[str, Node] = {}
        self.open: set[int] = set()  # ids of the collections not yet closed

    def _anchor(self, event: yaml.NodeEvent, node: Node) -> None:
        anchor = event.anchor
        if anchor is None:
            return
        if anchor in self.anchors:
            raise _error(self.file, event, (), f"the anchor &{anchor} is defined twice",
                         "give each anchor its own name")
        self.anchors[anchor] = node

    def _tag(self, event: yaml.NodeEvent, kind: type[Node], value: str | None) -> str:
        tag = getattr(event, "tag", None)
        if tag is None or tag == "!":
            implicit = getattr(event, "implicit", True)
            tag = self.loader.resolve(kind, value, implicit)
        return str(tag)

    def compose(self) -> Node | None:
        """Return the root node of the stream's one document (None when it is empty)."""
        ld = self.loader
        ld.get_event()  # StreamStartEvent
        if ld.check_event(StreamEndEvent):
            return None
        ld.get_event()  # DocumentStartEvent
        root = self._document()
        ld.get_event()  # DocumentEndEvent
        if not ld.check_event(StreamEndEvent):
            event = ld.get_event()
            raise _error(self.file, event, (), "the file holds more than one YAML document",
                         "remove the '---' or '...' that starts a second document")
        return root

    def _document(self) -> Node:
        ld = self.loader
        stack: list[list[Any]] = []  # [collection node, pending key node or None]
        while True:
            event: Any = ld.get_event()
            node: Any = None
            if isinstance(event, AliasEvent):
                target = self.anchors.get(str(event.anchor))
                if target is None:
                    raise _error(self.file, event, (), f"the alias *{event.anchor} has no "
                                 "anchor before it", f"define &{event.anchor} before using it")
                if id(target) in self.open:
                    raise _error(self.file, event, (), f"the alias *{event.anchor} refers to "
                                 "a collection that contains it", "an anchor's content cannot "
                                 "include an alias of itself: write the value out")
                node = target
            elif isinstance(event, ScalarEvent):
                start: Any = event.start_mark
                end: Any = event.end_mark
                node = ScalarNode(self._tag(event, ScalarNode, event.value), event.value,
                                  start, end, style=event.style)
                self._anchor(event, node)
            elif isinstance(event, CollectionStartEvent):
                if len(stack) >= self.max_depth:
                    raise _too_deep(self.file, event, (), self.max_depth)
                cls: Any = SequenceNode if isinstance(event, SequenceStartEvent) else MappingNode
                coll = cls(self._tag(event, cls, None), [], event.start_mark, None,
                           flow_style=event.flow_style)
                self._anchor(event, coll)
                self.open.add(id(coll))
                stack.append([coll, None])
                continue
            elif isinstance(event, (SequenceEndEvent, MappingEndEvent)):
                node = stack.pop()[0]
                node.end_mark = event.end_mark
                self.open.discard(id(node))
            elif isinstance(event, (DocumentStartEvent, DocumentEndEvent, StreamStartEvent,
                                    StreamEndEvent)):  # pragma: no cover - the parser's order
                raise _error(self.file, event, (), "malformed YAML: unexpected "
                             "end of the document", "check the file is one YAML document")
            if not stack:
                return node
            top = stack[-1]
            if isinstance(top[0], SequenceNode):
                top[0].value.append(node)
            elif top[1] is None:
                top[1] = node
            else:
                top[0].value.append((top[1], node))
                top[1] = None


class _Builder:
    """Turn a node graph into plain data with an explicit stack, counting expanded nodes."""

    def __init__(self, locs: Locations, max_nodes: int, max_depth: int,
                 max_int_chars: int) -> None:
        self.locs = locs
        self.max_nodes = max_nodes
        self.max_depth = max_depth
        self.max_int_chars = max_int_chars
        self.count = 0
        self.constructor = yaml.SafeLoader("")

    def error(self, node: Node, path: KeyPath, message: str, hint: str) -> SpecError:
        return _error(self.locs.file, node, path, message, hint)

    def build(self, root: Node) -> Any:
        """Return the data of ``root``, children in document order."""
        result: list[Any] = [None]
        # tasks: ("node", node, path, setter) or ("key", key node, value node, path, dict)
        todo: list[tuple[Any, ...]] = [("node", root, (), lambda v: result.__setitem__(0, v))]
        while todo:
            task = todo.pop()
            if task[0] == "key":
                self._key(todo, *task[1:])
            else:
                self._node(todo, *task[1:])
        return result[0]

    def _key(self, todo: list[tuple[Any, ...]], knode: Node, vnode: Node, path: KeyPath,
             out: dict[str, Any]) -> None:
        if not isinstance(knode, ScalarNode):
            raise self.error(knode, path, "a mapping key must be a plain name",
                             "write keys as names, not lists or mappings")
        if knode.tag == "tag:yaml.org,2002:merge":
            raise self.error(knode, path, "YAML merge keys (<<) are not supported",
                             "write the keys out")
        key = self._scalar(knode, path)
        if not isinstance(key, str) or knode.tag != "tag:yaml.org,2002:str":
            raise self.error(knode, path, f"the key {_short(key)} is not a name",
                             "quote it or rename it: keys are names such as r1 or p8")
        sub = path + (key,)
        if key in out:
            raise self.error(knode, sub, f"duplicate key {_short(key)}",
                             f"remove one of the {_short(key)} entries")
        self.locs.keys[sub] = _mark(knode)
        out[key] = None
        todo.append(("node", vnode, sub, lambda v: out.__setitem__(key, v)))

    def _node(self, todo: list[tuple[Any, ...]], node: Node, path: KeyPath,
              setter: Callable[[Any], None]) -> None:
        self.count += 1
        if self.count > self.max_nodes:
            raise self.error(node, path, f"the document expands to more than {self.max_nodes} "
                             "YAML nodes", "remove anchors/aliases that multiply content, or "
                             "split the spec")
        self.locs.values.setdefault(path, _mark(node))
        if node.tag not in _TAGS:
            raise self.error(node, path, f"bad YAML value: the tag {node.tag!r} is not allowed",
                             "use plain YAML: numbers, strings, true/false, lists, mappings")
        if isinstance(node, (MappingNode, SequenceNode)) and len(path) >= self.max_depth:
            raise _too_deep(self.locs.file, node, path, self.max_depth)
        if isinstance(node, MappingNode):
            out: dict[str, Any] = {}
            setter(out)
            todo.extend(("key", k, v, path, out) for k, v in reversed(node.value))
        elif isinstance(node, SequenceNode):
            items: list[Any] = [None] * len(node.value)
            setter(items)
            todo.extend(("node", v, path + (i,), _item_setter(items, i))
                        for i, v in reversed(list(enumerate(node.value))))
        else:
            setter(self._scalar(node, path))

    def _scalar(self, node: Node, path: KeyPath) -> Any:
        if node.tag == _INT and len(node.value) > self.max_int_chars:
            raise self.error(node, path, f"an integer written with {len(node.value)} "
                             f"characters, over the limit of {self.max_int_chars}",
                             "no value of a spec needs that many digits")
        try:
            return self.constructor.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, OverflowError) as exc:
            problem = getattr(exc, "problem", None) or "cannot be read"
            raise self.error(node, path, f"bad YAML value: {problem}",
                             "write a plain number, string, true/false or a list") from None


def _item_setter(items: list[Any], i: int) -> Callable[[Any], None]:
    return lambda v: items.__setitem__(i, v)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _yaml_error(exc: yaml.YAMLError, text: str, file: str | None,
                max_depth: int = MAX_DEPTH) -> SpecError:
    """Return PyYAML's error ``exc`` as a located :class:`SpecError`."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        if exc.problem == "exceeded maximum nesting depth":  # libyaml's own bound, ahead
            return SpecError(f"the document nests collections more than {max_depth} deep",
                             hint="no spec needs that: flatten the lists and mappings here",
                             location=Location(file=file, line=line, column=col))
        problem = exc.problem or exc.context or "malformed YAML"
        return SpecError(f"malformed YAML: {problem}",
                         hint="check indentation, colons and brackets near this place",
                         location=Location(file=file, line=line, column=col))
    if isinstance(exc, yaml.reader.ReaderError):
        line, col = line_column(text, exc.position)
        return SpecError(f"the character {chr(exc.character)!r} (U+{exc.character:04X}) is "
                         "not allowed in YAML", hint="remove it, or write it as an escape "
                         "in a double-quoted string", location=Location(
                             file=file, line=line, column=col))
    return SpecError(f"malformed YAML: {exc}", hint="check the file is one YAML document",
                     location=Location(file=file, line=1, column=1))


def load_located(text: str, *, file: str | None = None, max_nodes: int = 200_000,
                 max_depth: int = MAX_DEPTH, max_int_chars: int = MAX_INT_CHARS
                 ) -> tuple[Any, Locations]:
    """Return the data of one YAML document and the places of its keys and values.

    Raise :class:`~ltlreact.errors.SpecError` (located) for malformed YAML,
    unsupported tags, non-name or duplicate keys, recursive or undefined
    aliases, collections nested over ``max_depth``, integers written with
    over ``max_int_chars`` characters, or a document over ``max_nodes``
    nodes once aliases are expanded.
    """
    locs = Locations(file=file)
    loader: Any = None
    parser = _PARSER
    try:
        encoded: bytes | None = text.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate: the pure-Python reader names it
        parser, encoded = yaml.SafeLoader, None
    try:
        loader = parser(text)  # its reader refuses control characters at once
        node = _Composer(loader, file, max_depth).compose()
    except yaml.YAMLError as exc:
        if isinstance(exc, yaml.reader.ReaderError) and parser is not yaml.SafeLoader \
                and encoded is not None:  # libyaml counts bytes, not characters
            exc.position = len(encoded[:exc.position].decode("utf-8", "ignore"))
        raise _yaml_error(exc, text, file, max_depth) from None
    finally:
        if loader is not None:
            loader.dispose()
    if node is None:
        return None, locs
    return _Builder(locs, max_nodes, max_depth, max_int_chars).build(node), locs
