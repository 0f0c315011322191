"""Declared fields of the spec models: one description drives validation and the JSON Schema.

Each model of :mod:`ltlreact.spec.model` is a frozen dataclass whose fields
carry a *kind* in their metadata (:func:`spec`): a string, an integer with a
lower bound, a cell, a choice among literals, a list, a mapping, another
model... The same kinds

- check and normalise plain data (loaded YAML) with :func:`issues_of` /
  :func:`from_data`, which report every problem as an :class:`Issue` at its
  key path (an unknown key at the key with the keys allowed there, a missing
  key at its parent, a bad value at the value with what the key takes);
- check and normalise the arguments of a model's constructor
  (:func:`check_instance`, from ``__post_init__``), raising
  :class:`ModelError`;
- generate the JSON Schema (draft 2020-12) of a model, :func:`json_schema_of`.

A model may add one rule over its checked values (``_rule``, e.g. "exactly
one of grid and graph"); it runs only when every field is valid, and its
message is placed at the model's own mapping.

>>> from dataclasses import dataclass, field
>>> @dataclass(frozen=True)
... class Pair:
...     a: int = field(metadata=spec(Int(ge=1)))
...     b: tuple[str, ...] = field(default=(), metadata=spec(Seq(Str())))
...     def __post_init__(self) -> None:
...         check_instance(self)
>>> from_data(Pair, {"a": 2, "b": ["x"]})
Pair(a=2, b=('x',))
>>> [(i.path, i.kind, i.message) for i in issues_of(Pair, {"a": 0, "c": 1})]
[(('a',), 'value', 'a takes an integer >= 1 (got 0)'), (('c',), 'unknown', "unknown key 'c'")]
>>> Pair(a=True)
Traceback (most recent call last):
...
ltlreact.spec.fields.ModelError: Pair: a takes an integer >= 1 (got True)
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "Bool",
    "CellKind",
    "Choice",
    "Issue",
    "Kind",
    "Map",
    "ModelError",
    "ModelKind",
    "Opt",
    "PathKind",
    "Seq",
    "Str",
    "Int",
    "Row",
    "ShortForm",
    "check_data",
    "check_instance",
    "exactly_one",
    "from_data",
    "issues_of",
    "json_schema_of",
    "model_schema",
    "short",
    "spec",
]

KeyPath = tuple[str | int, ...]


@dataclass(frozen=True)
class Issue:
    """One problem of plain data: where (key path), which kind, and what is wrong.

    ``kind`` is ``"unknown"`` (a key the mapping does not take; ``allowed``
    lists the keys it takes), ``"missing"`` (a required key; ``path`` ends
    with it) or ``"value"`` (a bad value; ``value`` is what was written).
    """

    path: KeyPath
    kind: str
    message: str
    value: Any = None
    allowed: tuple[str, ...] = ()


class ModelError(ValueError):
    """A model was constructed with values its fields do not take."""

    def __init__(self, model: str, issues: list[Issue]) -> None:
        self.issues = tuple(issues)
        super().__init__(f"{model}: " + "; ".join(i.message for i in issues))


#: What a kind returns for a value it refuses (its issues are recorded).
_BAD: Any = object()


def short(value: Any) -> str:
    """Return ``repr(value)`` cut to 60 characters.

    >>> short("x" * 100)[-5:], short(7)
    ('xx...', '7')
    """
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _label(path: KeyPath) -> str:
    """Return how a message names the key at ``path``: ``size``, ``size[1]``."""
    tail = ""
    for part in reversed(path):
        if isinstance(part, int):
            tail = f"[{part}]" + tail
            continue
        return f"{part}{tail}"
    return "the document" if not tail else f"item{tail}"


class Kind(ABC):
    """What one field (or item) takes: checks a value, describes it, gives its schema."""

    #: a short text: what a value of this kind is ("an integer >= 1")
    desc = "a value"

    @abstractmethod
    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        """Return ``value`` normalised, or ``_BAD`` after recording its issues in ``out``."""

    @abstractmethod
    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        """Return the JSON Schema of this kind (model definitions go into ``defs``)."""

    def bad(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        """Record that ``value`` at ``path`` is not of this kind; return ``_BAD``."""
        out.append(Issue(path, "value", f"{_label(path)} takes {self.desc} (got {short(value)})",
                         value))
        return _BAD


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


class Str(Kind):
    """A string."""

    desc = "a string"

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        return value if isinstance(value, str) else self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": "string"}


class Int(Kind):
    """An integer (not a Boolean, not a float), at least ``ge`` if given."""

    def __init__(self, ge: int | None = None) -> None:
        self.ge = ge
        self.desc = "an integer" if ge is None else f"an integer >= {ge}"

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if not _is_int(value) or (self.ge is not None and value < self.ge):
            return self.bad(value, path, out)
        return value

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "integer"}
        if self.ge is not None:
            out["minimum"] = self.ge
        return out


class Bool(Kind):
    """``true`` or ``false``."""

    desc = "true or false"

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        return value if isinstance(value, bool) else self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": "boolean"}


class CellKind(Kind):
    """A grid cell ``[x, y]`` / ``[x, y, z]`` of integers (normalised to a tuple), or a name."""

    desc = "a cell [x, y] or [x, y, z] (integers), or a name"

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if isinstance(value, str):
            return value
        if isinstance(value, (list, tuple)) and len(value) in (2, 3) and all(
                _is_int(v) for v in value):
            return tuple(value)
        return self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"anyOf": [{"type": "array", "items": {"type": "integer"}, "minItems": 2,
                           "maxItems": 3}, {"type": "string"}]}


class Choice(Kind):
    """One of a few literal values (integers or strings, compared with their type)."""

    def __init__(self, *choices: int | str) -> None:
        self.choices = choices
        shown = [repr(c) for c in choices]
        self.desc = shown[0] if len(shown) == 1 else \
            "one of " + ", ".join(shown[:-1]) + " or " + shown[-1]

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        for c in self.choices:
            if type(value) is type(c) and value == c:
                return c
        return self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        if len(self.choices) == 1:
            return {"const": self.choices[0]}
        return {"enum": list(self.choices)}


class Opt(Kind):
    """``null`` (None) or a value of ``inner``."""

    def __init__(self, inner: Kind) -> None:
        self.inner = inner
        self.desc = inner.desc

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        return None if value is None else self.inner.conform(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"anyOf": [self.inner.schema(defs), {"type": "null"}]}


def _count(n: int, what: str) -> str:
    return f"{n} {what}" if n == 1 else f"{n} {what}s"


class Seq(Kind):
    """A list of ``item`` values (a tuple in Python), with ``min``/``max`` lengths."""

    def __init__(self, item: Kind, min: int = 0, max: int | None = None,  # noqa: A002
                 desc: str | None = None) -> None:
        self.item, self.min, self.max = item, min, max
        if desc is None:
            if max is None:
                size = f" of at least {_count(min, 'item')}" if min else ""
            else:
                size = f" of {_count(min, 'item')}" if max == min else f" of {min} to {max} items"
            desc = f"a list{size}, each {item.desc}"
        self.desc = desc

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if not isinstance(value, (list, tuple)):
            return self.bad(value, path, out)
        n = len(out)
        items = tuple(self.item.conform(v, path + (i,), out) for i, v in enumerate(value))
        if len(out) > n:
            return _BAD
        if len(items) < self.min or (self.max is not None and len(items) > self.max):
            return self.bad(value, path, out)
        return items

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "array", "items": self.item.schema(defs)}
        if self.min:
            out["minItems"] = self.min
        if self.max is not None:
            out["maxItems"] = self.max
        return out


class Row(Kind):
    """A fixed-length list of values of the given kinds (a tuple in Python)."""

    def __init__(self, *items: Kind, desc: str) -> None:
        self.items = items
        self.desc = desc

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if not isinstance(value, (list, tuple)) or len(value) != len(self.items):
            return self.bad(value, path, out)
        n = len(out)
        got = tuple(k.conform(v, path + (i,), out)
                    for i, (k, v) in enumerate(zip(self.items, value, strict=True)))
        return _BAD if len(out) > n else got

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": "array", "prefixItems": [k.schema(defs) for k in self.items],
                "items": False, "minItems": len(self.items), "maxItems": len(self.items)}


class Map(Kind):
    """A mapping of names to ``value`` values (a dict in Python), with at least ``min`` entries."""

    def __init__(self, value: Kind, min: int = 0, desc: str | None = None,  # noqa: A002
                 entry: str | None = None) -> None:
        self.value, self.min, self.entry = value, min, entry
        self.desc = desc or ("a mapping of names to " + value.desc
                             + (f", with at least {_count(min, 'entry')}" if min else ""))

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
            return self.bad(value, path, out)
        n = len(out)
        got = {}
        for k, v in value.items():
            m = len(out)
            got[k] = self.value.conform(v, path + (k,), out)
            if self.entry and len(out) == m + 1 and out[m].path == path + (k,) and \
                    out[m].message.startswith(f"{k} takes "):
                # name the entry by what it is: "robot r1 takes a mapping ..."
                out[m] = dataclasses.replace(out[m], message=f"{self.entry} {out[m].message}")
        if len(out) > n:
            return _BAD
        if len(got) < self.min:
            return self.bad(value, path, out)
        return got

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "object", "additionalProperties": self.value.schema(defs)}
        if self.min:
            out["minProperties"] = self.min
        return out


class PathKind(Kind):
    """A file path (a :class:`~pathlib.Path`; a string is converted). Not in spec files."""

    desc = "a path"

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if isinstance(value, Path):
            return value
        return Path(value) if isinstance(value, str) else self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": "string"}


class ModelKind(Kind):
    """A mapping checked against a model's declared fields (or an instance of the model)."""

    def __init__(self, model: type, desc: str | None = None) -> None:
        self.model = model
        self.desc = desc or "a mapping with the keys " + ", ".join(
            f.name for f in dataclasses.fields(model))

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        if isinstance(value, self.model):
            return value
        if not isinstance(value, Mapping):
            return self.bad(value, path, out)
        return _conform_model(self.model, value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        name = self.model.__name__
        if name not in defs:
            defs[name] = {}  # reserve the name: a model may refer to itself
            defs[name] = model_schema(self.model, defs)
        return {"$ref": f"#/$defs/{name}"}


class ShortForm(Kind):
    """A model written in full, or as the value of one of its fields alone (``s: true``)."""

    def __init__(self, model: type, key: str, short: Kind, desc: str) -> None:
        self.full = ModelKind(model)
        self.key, self.short = key, short
        self.desc = desc

    def conform(self, value: Any, path: KeyPath, out: list[Issue]) -> Any:
        n = len(out)
        if self.short.conform(value, path, out) is not _BAD:
            return _conform_model(self.full.model, {self.key: value}, path, out)
        del out[n:]
        if isinstance(value, (self.full.model, Mapping)):
            return self.full.conform(value, path, out)
        return self.bad(value, path, out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"anyOf": [self.short.schema(defs), self.full.schema(defs)]}


_MISSING = dataclasses.MISSING


def spec(kind: Kind, takes: str | None = None) -> dict[str, Any]:
    """Return the field metadata declaring ``kind`` (``takes``: what the docs call it)."""
    return {"kind": kind, "takes": takes}


def _declared(model: type) -> tuple[tuple[str, Kind, Any], ...]:
    """Return ``(name, kind, default)`` of each field of ``model`` (default ``_MISSING``)."""
    cached = model.__dict__.get("_declared_fields")
    if cached is not None:
        return cached  # type: ignore[no-any-return]
    out = []
    for f in dataclasses.fields(model):
        kind = f.metadata.get("kind")
        if not isinstance(kind, Kind):
            raise TypeError(f"{model.__name__}.{f.name} declares no kind")  # a programming error
        default = f.default if f.default is not _MISSING else (
            f.default_factory() if f.default_factory is not _MISSING else _MISSING)
        out.append((f.name, kind, default))
    got = tuple(out)
    setattr(model, "_declared_fields", got)  # noqa: B010 - a class attribute, set once
    return got


def _build(model: type, values: dict[str, Any]) -> Any:
    """Return an instance of ``model`` with ``values`` (already checked; no ``__post_init__``)."""
    obj: Any = object.__new__(model)
    for k, v in values.items():
        object.__setattr__(obj, k, v)
    return obj


def _fresh(default: Any) -> Any:
    """Return a default value safe to share (a new dict for a mutable default)."""
    return dict(default) if isinstance(default, dict) else default


def _conform_model(model: type, data: Mapping[str, Any], path: KeyPath,
                   out: list[Issue]) -> Any:
    """Check ``data`` against ``model``'s fields; return the instance or ``_BAD``."""
    n = len(out)
    values: dict[str, Any] = {}
    fields = _declared(model)
    for name, kind, default in fields:
        if name in data:
            values[name] = kind.conform(data[name], path + (name,), out)
        elif default is _MISSING:
            out.append(Issue(path + (name,), "missing", f"missing key {name!r}"))
        else:
            values[name] = _fresh(default)
    names = {name for name, _, _ in fields}
    allowed = tuple(sorted(names))
    for key in data:
        if key not in names:
            out.append(Issue(path + (key,), "unknown", f"unknown key {key!r}", allowed=allowed))
    if len(out) > n:
        return _BAD
    rule: Callable[[Mapping[str, Any]], str | None] | None = getattr(model, "_rule", None)
    if rule is not None:
        why = rule(values)
        if why is not None:
            out.append(Issue(path, "value", f"{why} (got {short(dict(data))})", dict(data)))
            return _BAD
    return _build(model, values)


def check_data(model: type, data: Any, root: KeyPath = ()) -> tuple[Any, list[Issue]]:
    """Return ``(instance or None, issues)`` of plain ``data`` read as ``model`` at ``root``."""
    out: list[Issue] = []
    got = ModelKind(model).conform(data, root, out)
    return (None if got is _BAD else got), out


def issues_of(model: type, data: Any, root: KeyPath = ()) -> list[Issue]:
    """Return every issue of plain ``data`` read as ``model`` (empty if it is valid)."""
    return check_data(model, data, root)[1]


def from_data(model: type, data: Any) -> Any:
    """Return ``model`` built from plain ``data`` (lists, dicts); raise :class:`ModelError`."""
    out: list[Issue] = []
    got = ModelKind(model).conform(data, (), out)
    if got is _BAD:
        raise ModelError(model.__name__, out)
    return got


def check_instance(obj: Any) -> None:
    """Check and normalise the fields of a just-constructed model; raise :class:`ModelError`."""
    model = type(obj)
    out: list[Issue] = []
    values: dict[str, Any] = {}
    for name, kind, _ in _declared(model):
        was = getattr(obj, name)
        got = kind.conform(was, (name,), out)
        if got is not was and got is not _BAD:
            object.__setattr__(obj, name, got)
        values[name] = got
    if out:
        raise ModelError(model.__name__, out)
    rule = getattr(model, "_rule", None)
    if rule is not None:
        why = rule(values)
        if why is not None:
            raise ModelError(model.__name__, [Issue((), "value", why)])


def exactly_one(a: str, b: str) -> Callable[[Mapping[str, Any]], str | None]:
    """Return a model rule: exactly one of the fields ``a`` and ``b`` is set (not None)."""

    def rule(v: Mapping[str, Any]) -> str | None:
        if (v[a] is None) == (v[b] is None):
            return f"give exactly one of {a} and {b}"
        return None

    return rule


def _json_default(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_json_default(v) for v in value]
    if isinstance(value, dict):
        return {k: _json_default(v) for k, v in value.items()}
    return value


def model_schema(model: type, defs: dict[str, Any]) -> dict[str, Any]:
    """Return the JSON Schema object of ``model`` (its sub-models go into ``defs``)."""
    props: dict[str, Any] = {}
    required = []
    meta = {f.name: f.metadata for f in dataclasses.fields(model)}
    for name, kind, default in _declared(model):
        prop = kind.schema(defs)
        takes = meta[name].get("takes")
        if takes:
            prop = {**prop, "description": takes}
        if default is _MISSING:
            required.append(name)
        elif not isinstance(default, dict) or default:
            prop = {**prop, "default": _json_default(default)}
        props[name] = prop
    out: dict[str, Any] = {"type": "object", "title": getattr(model, "_title", model.__name__),
                           "properties": props, "additionalProperties": False}
    doc = (model.__doc__ or "").strip()
    if doc:
        out["description"] = doc
    if required:
        out["required"] = required
    return out


def json_schema_of(model: type) -> dict[str, Any]:
    """Return the JSON Schema (draft 2020-12) of files written as ``model``."""
    defs: dict[str, Any] = {}
    out = model_schema(model, defs)
    defs.pop(model.__name__, None)
    schema: dict[str, Any] = {"$schema": "https://json-schema.org/draft/2020-12/schema", **out}
    if defs:
        schema["$defs"] = dict(sorted(defs.items()))
    return schema
