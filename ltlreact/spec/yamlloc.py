"""Safe YAML loading that remembers where every key and value was written.

PyYAML's safe composer builds the node graph (no tags beyond YAML's core
schema, no Python objects); :func:`load_located` turns it into plain data and
a :class:`Locations` table mapping each key path to the 1-based line and
column of its key and of its value. Anchors and aliases are allowed, but the
expanded document is bounded by ``max_nodes`` so that a "billion laughs" file
is an error, not a hang.

>>> data, locs = load_located("a:\\n  b: [1, 2]\\n", file="x.yaml")
>>> data
{'a': {'b': [1, 2]}}
>>> locs.value(("a", "b", 1)), locs.key(("a", "b"))
((2, 10), (2, 3))
>>> format_path(("queries", 2, "then"))
'queries[2].then'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml

from ltlreact.errors import Location, SpecError

__all__ = ["KeyPath", "Locations", "load_located", "format_path"]

KeyPath = tuple[str | int, ...]


def format_path(path: Sequence[str | int]) -> str:
    """Return ``path`` written as ``robots.r1.start`` or ``queries[2].then``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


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
        """Return a :class:`~ltlreact.errors.Location` for ``path``."""
        where = self.nearest(path, at_key=at_key)
        line, col = where if where is not None else (None, None)
        return Location(file=self.file, line=line, column=col,
                        path=format_path(path) or None)


_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in
                  ("null", "bool", "int", "float", "str", "map", "seq"))


def _mark(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


class _Builder:
    def __init__(self, locs: Locations, max_nodes: int) -> None:
        self.locs = locs
        self.max_nodes = max_nodes
        self.count = 0
        self.constructor = yaml.SafeLoader("")

    def error(self, node: yaml.Node, path: KeyPath, message: str, hint: str) -> SpecError:
        line, col = _mark(node)
        return SpecError(message, hint=hint, location=Location(
            file=self.locs.file, line=line, column=col, path=format_path(path) or None))

    def build(self, node: yaml.Node, path: KeyPath) -> Any:
        self.count += 1
        if self.count > self.max_nodes:
            raise self.error(node, path, f"the document expands to more than {self.max_nodes} "
                             "YAML nodes", "remove anchors/aliases that multiply content, or "
                             "split the spec")
        self.locs.values.setdefault(path, _mark(node))
        if node.tag not in _TAGS:
            raise self.error(node, path, f"bad YAML value: the tag {node.tag!r} is not allowed",
                             "use plain YAML: numbers, strings, true/false, lists, mappings")
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Any] = {}
            for knode, vnode in node.value:
                if not isinstance(knode, yaml.ScalarNode):
                    raise self.error(knode, path, "a mapping key must be a plain name",
                                     "write keys as names, not lists or mappings")
                if knode.tag == "tag:yaml.org,2002:merge":
                    raise self.error(knode, path, "YAML merge keys (<<) are not supported",
                                     "write the keys out")
                key = self.constructor.construct_scalar(knode)
                if not isinstance(key, str) or knode.tag != "tag:yaml.org,2002:str":
                    raise self.error(knode, path, f"the key {key!r} is not a name",
                                     "quote it or rename it: keys are names such as r1 or p8")
                sub = path + (key,)
                if key in out:
                    raise self.error(knode, sub, f"duplicate key {key!r}",
                                     f"remove one of the {key!r} entries")
                self.locs.keys[sub] = _mark(knode)
                out[key] = self.build(vnode, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.build(v, path + (i,)) for i, v in enumerate(node.value)]
        try:
            return self.constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or "cannot be read"
            raise self.error(node, path, f"bad YAML value: {problem}",
                             "write a plain number, string, true/false or a list") from None


def load_located(text: str, *, file: str | None = None,
                 max_nodes: int = 200_000) -> tuple[Any, Locations]:
    """Return the data of one YAML document and the places of its keys and values.

    Raise :class:`~ltlreact.errors.SpecError` (located) for malformed YAML,
    unsupported tags, non-name or duplicate keys, or a document over
    ``max_nodes`` nodes once aliases are expanded.
    """
    locs = Locations(file=file)
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        col = mark.column + 1 if mark is not None else None
        problem = exc.problem or exc.context or "malformed YAML"
        raise SpecError(f"malformed YAML: {problem}",
                        hint="check indentation, colons and brackets near this place",
                        location=Location(file=file, line=line, column=col)) from None
    except yaml.YAMLError as exc:
        raise SpecError(f"malformed YAML: {exc}", hint="check the file is one YAML document",
                        location=Location(file=file, line=1, column=1)) from None
    if node is None:
        return None, locs
    return _Builder(locs, max_nodes).build(node, ()), locs
