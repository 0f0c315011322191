"""Mutations of spec files and trace lines, for robustness runs of any reader of them.

Spec files and traces are untrusted input: a reader must answer every file
with a result or with a located error of its own error class, never with a
traceback or a hang. These mutators turn a valid file into an adversarial
one, in the ways such runs found readers breaking:

- ``byte_flip``: random bytes changed (often no longer UTF-8);
- ``text_edit``: characters inserted, deleted, lines duplicated or dropped;
- ``type_confusion``: one value replaced by a value of another kind;
- ``huge_number``: integers of thousands of digits, base-60 and hex integers,
  floats that overflow;
- ``unicode``: control characters, NUL, BOM, bidi marks, combining marks and
  astral characters in names and strings;
- ``deep_nesting``: collections nested hundreds or thousands deep, formulas
  nested in parentheses, prefix operators or chains of ``U`` (specs) and
  deep JSON arrays and objects (traces);
- ``alias_bomb``: recursive aliases, undefined aliases and exponential
  "billion laughs" anchors (specs);
- ``long_name``: names, paths and strings of thousands of characters;
- ``lines``: lines truncated, dropped, repeated or moved (traces);
- ``value_change``: one value changed within its type (a Boolean flipped, a
  coordinate or a step moved), so the record stays well formed (traces).

Each mutator is a plain function of a :class:`random.Random` (so a benchmark
can replay a campaign from a seed); :func:`spec_mutants` and
:func:`trace_mutants` wrap them as Hypothesis strategies. A mutant is
``(kind, data)`` with ``data`` the bytes of the whole file. :func:`call_bounded`
runs one reader call with a wall-clock bound, so that a hang is reported as
one instead of stopping the run.

>>> import random
>>> kind, data = mutate_spec("a: [1, 2]\\n", random.Random(3), "deep_nesting")
>>> kind, max(data.count(b"["), data.count(b"{")) > 100
('deep_nesting', True)
>>> outcome = call_bounded(lambda: 1 + 1, 5.0)
>>> outcome.value, outcome.hung
(2, False)
"""

from __future__ import annotations

import json
import random
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import yaml
from hypothesis import strategies as st

__all__ = ["SPEC_KINDS", "TRACE_KINDS", "Bounded", "call_bounded", "mutate_spec",
           "mutate_trace", "spec_mutants", "trace_mutants"]

SPEC_KINDS = ("byte_flip", "text_edit", "type_confusion", "huge_number", "unicode",
              "deep_nesting", "alias_bomb", "long_name")
TRACE_KINDS = ("byte_flip", "text_edit", "type_confusion", "huge_number", "unicode",
               "deep_nesting", "long_name", "lines", "value_change")

_ODD = ["\x00", "\x01", "\x07", "\x1b", "\x7f", "\x85", "\ufeff", "\u200b", "\u202e",
        "\u2028", "\u0301", "\U0001f916", "\uffff", "é", "∧", "□", "◇", "¬", "\t", "\r",
        '"', "'", "\\", ":", "#", "&", "*", "!", "%", "@", "`", "|", ">", "{", "}", "[", "]"]
_PUNCT = list(":[]{},-#'\"&*!|>%@ \n\t()0123456789xyzGFXUW")
_FORMULA_KEYS = ("when", "then", "formula", "phi")
T = TypeVar("T")


def _flip(data: bytes, rng: random.Random) -> bytes:
    buf = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        if not buf:
            break
        i = rng.randrange(len(buf))
        buf[i] = rng.choice([buf[i] ^ (1 << rng.randrange(8)), rng.randrange(256),
                             0x80, 0xff, 0xc3, 0x00])
    return bytes(buf)


def _edit(text: str, rng: random.Random) -> str:
    for _ in range(rng.randint(1, 3)):
        lines = text.split("\n")
        op = rng.choice(["insert", "delete", "dup_line", "drop_line", "swap_lines", "truncate"])
        if op == "insert":
            i = rng.randint(0, len(text))
            text = text[:i] + "".join(rng.choice(_PUNCT) for _ in range(rng.randint(1, 4))) \
                + text[i:]
        elif op == "delete":
            i = rng.randint(0, max(0, len(text) - 1))
            text = text[:i] + text[i + rng.randint(1, 8):]
        elif op == "truncate":
            text = text[:rng.randint(0, len(text))]
        else:
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            if op == "dup_line":
                lines.insert(j, lines[i])
            elif op == "drop_line":
                del lines[i]
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
    return text


def _huge_int(rng: random.Random) -> str:
    return rng.choice([
        "9" * rng.choice([20, 400, 4301, 5000, 20_000]),
        "-" + "1" * rng.choice([19, 4400]),
        "0x" + "f" * rng.choice([30, 5000]),
        "0b" + "1" * 3000,
        ":".join(["59"] * rng.choice([3, 2000])),
        "1e309", "-1e309", "1" + "0" * 400 + ".5", ".nan", ".inf", "1_000_000_000_000_000_000",
        str(2 ** 63), str(-(2 ** 63) - 1), "123456789" * 600,
    ])


def _unicode(rng: random.Random) -> str:
    return "".join(rng.choice(_ODD) for _ in range(rng.randint(1, 6)))


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Return every path into ``data`` (lists and mappings), iteratively."""
    out: list[tuple[Any, ...]] = []
    todo: list[tuple[tuple[Any, ...], Any]] = [(prefix, data)]
    while todo:
        path, value = todo.pop()
        out.append(path)
        if isinstance(value, dict):
            todo.extend((path + (k,), v) for k, v in value.items())
        elif isinstance(value, list):
            todo.extend((path + (i,), v) for i, v in enumerate(value))
    return out


def _replace(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    parent[path[-1]] = value
    return data


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        data = data[k]
    return data


def _other_value(rng: random.Random) -> Any:
    return rng.choice([None, True, False, 0, -1, 1.5, float("nan"), "", "x", "p1", [], [0],
                       [[0, 0]], {}, {"a": 1}, [None], "G(", 10 ** 30, [1, "a", None],
                       {"cells": "p1"}, "0" * 50, [[-1, -1]], [[10 ** 9, 0]]])


def _deep(rng: random.Random, depth: int) -> str:
    inner = rng.choice(["1", "a", "[]", "{}"])
    style = rng.choice(["list", "map", "mixed"])
    if style == "list":
        return "[" * depth + inner + "]" * depth
    if style == "map":
        return "{a: " * depth + inner + "}" * depth
    return "".join(rng.choice(["[", "{a: "]) for _ in range(depth)) + inner  # unclosed


def _deep_formula(rng: random.Random, atom: str) -> str:
    n = rng.choice([150, 199, 201, 300, 1000, 2500])
    return rng.choice([
        "(" * n + atom + ")" * n,
        "!" * n + atom,
        "X " * n + atom,
        "G(F(" * (n // 2) + atom + "))" * (n // 2),
        " U ".join([atom] * n),
        " -> ".join([atom] * n),
        "X(" * n + atom + ")" * n,
        "F(" + atom + " & " + "F(" * n + atom + ")" * n + ")",
        "(" * n + atom,  # unclosed
        "G[0..200] F[0..200] " + atom,
        "X[" + "9" * 30 + "] " + atom,
        " & ".join(f"F {atom}" for _ in range(n)),
    ])


def _yaml_dump(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=1 << 16)


def _yaml_value_mutation(text: str, rng: random.Random, kind: str) -> str:
    """Parse ``text`` (a valid spec), change one value, and write it back."""
    data = yaml.safe_load(text)
    paths = _paths(data)
    path = rng.choice(paths)
    old = _get(data, path)
    if kind == "type_confusion":
        new: Any = _other_value(rng)
    elif kind == "long_name":
        n = rng.choice([300, 5000, 100_000])
        if isinstance(old, str):
            new = old + "x" * n
        elif path and isinstance(path[-1], str):  # rename the key
            parent = _get(data, path[:-1])
            key = path[-1] + "n" * n
            parent[key] = parent.pop(path[-1])
            return _yaml_dump(data)
        else:
            new = "y" * n
    elif kind == "unicode":
        if path and isinstance(path[-1], str) and rng.random() < 0.5:
            parent = _get(data, path[:-1])
            parent[path[-1] + _unicode(rng)] = parent.pop(path[-1])
            return _yaml_dump(data)
        new = (old if isinstance(old, str) else "") + _unicode(rng)
    else:  # deep_nesting of a value, or of a formula
        formulas = [p for p in paths if p and p[-1] in _FORMULA_KEYS
                    and isinstance(_get(data, p), str)]
        if formulas and rng.random() < 0.6:
            path = rng.choice(formulas)
            atoms = [w for w in _get(data, path).replace("(", " ").replace(")", " ").split()
                     if w.isidentifier() and w not in ("F", "G", "X", "U", "W")] or ["p"]
            new = _deep_formula(rng, rng.choice(atoms))
        else:
            return _splice_value(text, rng, _deep(rng, rng.choice([150, 201, 300, 3000, 50_000])))
    return _yaml_dump(_replace(data, path, new))


def _splice_value(text: str, rng: random.Random, value: str) -> str:
    """Put ``value`` after a random ``key:`` of ``text`` (keeping the rest as written)."""
    lines = text.split("\n")
    keyed = [i for i, ln in enumerate(lines) if ":" in ln and not ln.lstrip().startswith("#")]
    if not keyed:
        return text + "\nx: " + value + "\n"
    i = rng.choice(keyed)
    head = lines[i].split(":", 1)[0]
    lines[i] = f"{head}: {value}"
    return "\n".join(lines)


def _numbers(text: str, rng: random.Random) -> str:
    """Replace a random number written in ``text`` by a huge one."""
    spans = []
    i = 0
    while i < len(text):
        if text[i].isdigit() and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            j = i
            while j < len(text) and text[j].isdigit():
                j += 1
            spans.append((i, j))
            i = j
        else:
            i += 1
    if not spans:
        return text + "\nx: " + _huge_int(rng) + "\n"
    for _ in range(rng.randint(1, 2)):
        a, b = rng.choice(spans)
        text = text[:a] + _huge_int(rng) + text[b:]
        spans = [(a, b)]  # a second pass changes the same place
    return text


def _alias_bomb(text: str, rng: random.Random) -> str:
    choice = rng.randrange(6)
    if choice == 0:
        return _splice_value(text, rng, "&r [*r]")
    if choice == 1:
        return _splice_value(text, rng, "&s {a: *s}")
    if choice == 2:
        return _splice_value(text, rng, "*undefined")
    if choice == 3:
        levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
        levels += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
        return "\n".join(levels) + "\n" + text
    if choice == 4:
        return _splice_value(text, rng, "&d [" + "[" * 150 + "1" + "]" * 150 + "]") + \
            "\ndeep: [" + ", ".join(["*d"] * 3) + "]\n"
    return "&top\n" + text + "\nself: *top\n"


def mutate_spec(text: str, rng: random.Random, kind: str | None = None) -> tuple[str, bytes]:
    """Return ``(kind, bytes)``: spec ``text`` mutated one way (``kind``, or a random one)."""
    kind = kind or rng.choice(SPEC_KINDS)
    if kind == "byte_flip":
        return kind, _flip(text.encode("utf-8"), rng)
    if kind == "text_edit":
        out = _edit(text, rng)
    elif kind == "huge_number":
        out = _numbers(text, rng)
    elif kind == "alias_bomb":
        out = _alias_bomb(text, rng)
    elif kind == "unicode" and rng.random() < 0.4:
        i = rng.randint(0, len(text))
        out = text[:i] + _unicode(rng) + text[i:]
    else:
        out = _yaml_value_mutation(text, rng, kind)
    return kind, out.encode("utf-8", "surrogatepass")


def _deep_json(rng: random.Random) -> str:
    n = rng.choice([150, 201, 1000, 5000, 100_000])
    return rng.choice(["[" * n + "]" * n, '{"a": ' * n + "1" + "}" * n, "[" * n,
                       "[{\"a\": " * (n // 2) + "0" + "}]" * (n // 2)])


def _json_value_mutation(line: str, rng: random.Random, kind: str) -> str:
    rec = json.loads(line)
    paths = _paths(rec)
    path = rng.choice(paths)
    old = _get(rec, path)
    if kind == "type_confusion":
        return json.dumps(_replace(rec, path, _other_value(rng)))
    if kind == "value_change":
        if isinstance(old, bool):
            new: Any = not old
        elif isinstance(old, int):
            new = old + rng.choice([-1, 1, 2, -old - 1, 10, 1000])
        elif isinstance(old, str):
            new = rng.choice(["", old[:-1], old + "x", "r1", "b1", "p1"])
        else:
            new = rng.choice([None, [0, 0], [10, 10], [-1, 3], {}, []])
        return json.dumps(_replace(rec, path, new))
    if kind == "long_name":
        n = rng.choice([300, 5000, 1_000_000])
        if path and isinstance(path[-1], str) and rng.random() < 0.5:
            parent = _get(rec, path[:-1])
            parent[path[-1] + "n" * n] = parent.pop(path[-1])
            return json.dumps(rec)
        return json.dumps(_replace(rec, path, (old if isinstance(old, str) else "") + "z" * n))
    if kind == "unicode":
        odd = _unicode(rng) + rng.choice(["", "\ud800", "\udfff"])
        if path and isinstance(path[-1], str) and rng.random() < 0.5:
            parent = _get(rec, path[:-1])
            parent[path[-1] + odd] = parent.pop(path[-1])
            return json.dumps(rec)
        return json.dumps(_replace(rec, path, (old if isinstance(old, str) else "") + odd))
    # huge_number and deep_nesting: write the value as raw JSON text
    raw = _deep_json(rng) if kind == "deep_nesting" else rng.choice([
        "9" * rng.choice([30, 4301, 10_000]), "-" + "9" * 5000, "1e400", "-1e400", "NaN",
        "Infinity", "-Infinity", "1" + "0" * 5000 + ".0", "1E" + "9" * 5000])
    marker = "\u0000MARK\u0000"
    text = json.dumps(_replace(rec, path, marker))
    return text.replace(json.dumps(marker), raw, 1)


def mutate_trace(lines: Sequence[str], rng: random.Random, kind: str | None = None
                 ) -> tuple[str, bytes]:
    """Return ``(kind, bytes)``: the trace ``lines`` with one or two lines mutated."""
    kind = kind or rng.choice(TRACE_KINDS)
    out = list(lines)
    if kind == "lines":
        for _ in range(rng.randint(1, 2)):
            i, j = rng.randrange(len(out)), rng.randrange(len(out))
            op = rng.choice(["truncate", "drop", "dup", "move", "blank", "cut_file"])
            if op == "truncate":
                out[i] = out[i][:rng.randint(0, len(out[i]))]
            elif op == "drop" and len(out) > 1:
                del out[i]
            elif op == "dup":
                out.insert(j, out[i])
            elif op == "move":
                out.insert(j, out.pop(i))
            elif op == "blank":
                out.insert(j, rng.choice(["", " ", "\t", "null", "{}", "[]"]))
            else:
                out = out[:i + 1]
        return kind, ("\n".join(out) + "\n").encode("utf-8", "surrogatepass")
    i = rng.choice([0, 1, len(out) - 1, rng.randrange(len(out))])
    if kind == "byte_flip":
        data = [ln.encode("utf-8") for ln in out]
        data[i] = _flip(data[i], rng)
        return kind, b"\n".join(data) + b"\n"
    if kind == "text_edit":
        out[i] = _edit(out[i], rng).replace("\n", " ")
    else:
        try:
            out[i] = _json_value_mutation(out[i], rng, kind)
        except ValueError:
            out[i] = out[i] + _unicode(rng)
    return kind, ("\n".join(out) + "\n").encode("utf-8", "surrogatepass")


def spec_mutants(seeds: Sequence[str], kinds: Sequence[str] = SPEC_KINDS
                 ) -> st.SearchStrategy[tuple[str, bytes]]:
    """Return a strategy of mutated spec files ``(kind, bytes)`` from the texts ``seeds``."""
    return st.builds(lambda seed, kind, rng: mutate_spec(seed, rng, kind),
                     st.sampled_from(list(seeds)), st.sampled_from(list(kinds)),
                     st.randoms(use_true_random=False))


def trace_mutants(traces: Sequence[Sequence[str]], kinds: Sequence[str] = TRACE_KINDS
                  ) -> st.SearchStrategy[tuple[int, str, bytes]]:
    """Return a strategy of ``(index of the trace, kind, bytes)`` mutated from ``traces``."""
    return st.builds(lambda i, kind, rng: (i, *mutate_trace(traces[i], rng, kind)),
                     st.integers(0, len(traces) - 1), st.sampled_from(list(kinds)),
                     st.randoms(use_true_random=False))


class _Hang(BaseException):
    """Raised by the alarm inside a call that ran past its bound."""


@dataclass(frozen=True)
class Bounded(Generic[T]):
    """The outcome of one bounded call: its value or exception, its time, whether it hung."""

    value: T | None
    error: BaseException | None
    seconds: float
    hung: bool


def call_bounded(fn: Callable[[], T], seconds: float) -> Bounded[T]:
    """Call ``fn()``; stop it after ``seconds`` (main thread: SIGALRM) and report a hang.

    Code inside a C extension (Spot) runs on until it returns to Python; it
    is then stopped, and its time still says it hung. Off the main thread the
    call is only timed.
    """
    use_alarm = (threading.current_thread() is threading.main_thread()
                 and hasattr(signal, "setitimer"))
    old: Any = None

    def _ring(signum: int, frame: Any) -> None:
        raise _Hang

    if use_alarm:
        old = signal.signal(signal.SIGALRM, _ring)
        signal.setitimer(signal.ITIMER_REAL, seconds)
    start = time.perf_counter()
    value: T | None = None
    error: BaseException | None = None
    hung = False
    try:
        try:
            value = fn()
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
    except _Hang:
        hung = True
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001 - every other exception is the finding
        error = exc
    finally:
        if use_alarm:
            signal.signal(signal.SIGALRM, old)
    elapsed = time.perf_counter() - start
    return Bounded(value, error, elapsed, hung or elapsed > seconds)
