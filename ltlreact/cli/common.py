"""What the commands share: the bundled default spec, the naming of groups, quiet imports."""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator, Sequence
from pathlib import Path

from ltlreact.errors import LtlreactError

__all__ = ["DEFAULT_SPEC", "default_spec", "group_name", "group_label", "imports_without_gc"]

#: The spec that ``run`` and ``check`` use without an argument.
DEFAULT_SPEC = "examples/surveillance/spec.yaml"


def default_spec() -> Path:
    """Return the bundled surveillance spec: under the current folder, else in the checkout.

    The same from any directory, for every verb that takes an optional SPEC.
    """
    here = Path(DEFAULT_SPEC)
    if here.is_file():
        return here
    repo = Path(__file__).resolve().parents[2] / DEFAULT_SPEC
    if repo.is_file():
        return repo
    raise LtlreactError(f"the default spec {DEFAULT_SPEC} is not here",
                        hint="pass a SPEC file (the bundled examples are in the "
                             "repository's examples/ folder)")


def group_name(index: int) -> str:
    """Return the name of group ``index`` (0-based) of *creategroup* in every output.

    >>> group_name(0)
    'omega1'
    """
    return f"omega{index + 1}"


def group_label(index: int, queries: Sequence[str], robots: Sequence[str]) -> str:
    """Return ``omega1 {q1, q2}  robots {r1}``, the way outputs show a group.

    >>> group_label(1, ["phi2"], ["r3"])
    'omega2 {phi2}  robots {r3}'
    """
    return f"{group_name(index)} {{{', '.join(queries)}}}  robots {{{', '.join(robots)}}}"


@contextlib.contextmanager
def imports_without_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector while a command imports its modules.

    Importing ltlreact's modules allocates tens of thousands of objects that
    live until the process ends (classes, functions, tables), and each burst
    made the collector walk them again: 5-15 ms of a ``ltlreact plan``
    process. The collector is restored as it was; nothing is frozen
    (``gc.freeze`` would be permanent for a process that calls
    :func:`ltlreact.cli.main.main` in-process, such as a test runner).
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
