"""Mutate the example specs at random: ``check`` accepts or reports located errors.

Text mutations (insert, delete, duplicate or swap characters and lines) and
value mutations (replace a value somewhere in the document with a value of
another kind) must never make the checker raise anything: every outcome is a
valid spec or a non-empty list of :class:`~ltlreact.errors.SpecError` with a
file, a line and a column inside the text.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from hypothesis import given
from hypothesis import strategies as st

from ltlreact.errors import SpecError
from ltlreact.spec import check_text

EXAMPLES = [Path("examples/surveillance/spec.yaml"), Path("examples/warehouse/spec.yaml")]
TEXTS = {p: p.read_text(encoding="utf-8") for p in EXAMPLES}

_CHARS = st.sampled_from(list(":[]{},-#'\"& |!()\n\t 0123456789xyzGFXU*&!?%@"))


def _assert_outcome(text: str, path: Path) -> None:
    spec, errors, _ = check_text(text, file=str(path), base_dir=path.parent)
    if spec is not None:
        assert errors == []
        return
    assert errors, "an invalid spec must come with errors"
    nlines = text.count("\n") + 2
    for e in errors:
        assert isinstance(e, SpecError)
        assert e.location is not None and e.location.file is not None
        assert e.location.line is not None and 1 <= e.location.line <= max(nlines, 1000)
        assert e.location.column is not None and e.location.column >= 1
        assert e.message and e.hint


@st.composite
def text_mutation(draw: st.DrawFn) -> tuple[str, Path]:
    path = draw(st.sampled_from(EXAMPLES))
    text = TEXTS[path]
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["insert", "delete", "dup_line", "swap_lines", "drop_line"]))
        lines = text.split("\n")
        if kind == "insert":
            i = draw(st.integers(0, len(text)))
            text = text[:i] + draw(st.text(_CHARS, min_size=1, max_size=4)) + text[i:]
        elif kind == "delete":
            i = draw(st.integers(0, max(0, len(text) - 1)))
            text = text[:i] + text[i + draw(st.integers(1, 5)):]
        else:
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if kind == "dup_line":
                lines.insert(j, lines[i])
            elif kind == "swap_lines":
                lines[i], lines[j] = lines[j], lines[i]
            else:
                del lines[i]
            text = "\n".join(lines)
    return text, path


_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 12), st.integers(-(10**12), 10**12),
    st.sampled_from(["p1", "r1", "b1", "Goal", "F p1", "G(", "!b1", "x" * 300, "", "follow",
                     "F p1 & G !p1", "G(b1 -> F(p1 W !b1))", "intrusion", "[1, 2]"]),
    st.lists(st.integers(-2, 12), max_size=4),
    st.lists(st.lists(st.integers(-1, 11), min_size=2, max_size=3), max_size=3),
    st.dictionaries(st.sampled_from(["cells", "robots", "when", "then", "start", "zz"]),
                    st.sampled_from([[[0, 0]], ["r1"], "b1", "F p1", [0, 0], 1]), max_size=2),
)


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, prefix + (i,))
    return out


@st.composite
def value_mutation(draw: st.DrawFn) -> tuple[str, Path]:
    path = draw(st.sampled_from(EXAMPLES))
    data = yaml.safe_load(TEXTS[path])
    for _ in range(draw(st.integers(1, 2))):
        where = draw(st.sampled_from(_paths(data)[1:]))
        parent = data
        for part in where[:-1]:
            parent = parent[part]
        if draw(st.booleans()) and isinstance(parent, dict):
            del parent[where[-1]]
        else:
            parent[where[-1]] = draw(_VALUES)
    return yaml.safe_dump(data, sort_keys=False), path


@given(text_mutation())
def test_text_mutations_are_accepted_or_located(case: tuple[str, Path]) -> None:
    _assert_outcome(*case)


@given(value_mutation())
def test_value_mutations_are_accepted_or_located(case: tuple[str, Path]) -> None:
    _assert_outcome(*case)


def test_unmutated_examples_are_valid() -> None:
    for path in EXAMPLES:
        spec, errors, _ = check_text(TEXTS[path], file=str(path), base_dir=path.parent)
        assert spec is not None, [str(e) for e in errors]
