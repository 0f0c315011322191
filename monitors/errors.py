r"""The exceptions of :mod:`monitors`, independent of ltlreact's hierarchy.

Every error names the input at fault (file, line of the trace, key path of the
spec, and the column where one is known) and says how to fix it. The command
prints ``str(error)`` and exits with :attr:`MonitorError.exit_code`; no
traceback reaches a user for these errors. Text taken from the input is
printable: control characters and lone surrogates in a message or key path
are written as escapes (a name in a trace cannot move the terminal's cursor
or stop the print).

>>> str(MalformedTrace("unknown robot r\x1b[2J\ud800", file="t.jsonl", line=3)).splitlines()[0]
't.jsonl:3: unknown robot r\\x1b[2J\\ud800'
"""

from __future__ import annotations

__all__ = [
    "MonitorError",
    "MalformedTrace",
    "MalformedSpec",
    "FormulaError",
    "RouteDisagreement",
]


def _printable(text: str) -> str:
    """Return ``text`` with control characters (but newlines) and lone surrogates escaped."""
    if text.isprintable() or all(c.isprintable() or c == "\n" for c in text):
        return text
    return "".join(c if c.isprintable() or c == "\n" else repr(c)[1:-1] for c in text)


class MonitorError(Exception):
    """Base class of every error :mod:`monitors` raises on purpose.

    Fix: read the message; it names the input at fault and what to change.
    """

    exit_code = 2
    hint: str | None = None

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 path: str | None = None, hint: str | None = None,
                 column: int | None = None) -> None:
        message = _printable(message)
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.path = None if path is None else _printable(path)
        if hint is not None:
            self.hint = hint

    def where(self) -> str:
        """Return ``file:line[:column]: key`` for the location, or an empty string."""
        parts = [p for p in (self.file, None if self.line is None else str(self.line)) if p]
        if self.line is not None and self.column is not None:
            parts.append(str(self.column))
        where = ":".join(parts)
        if self.path:
            where = f"{where}: {self.path}" if where else self.path
        return where

    def __str__(self) -> str:
        where = self.where()
        text = f"{where}: {self.message}" if where else self.message
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class MalformedTrace(MonitorError):
    """A trace file does not follow docs/trace-format.md at the line named.

    Fix: regenerate the trace, or correct the record at that line.
    """

    hint = "see docs/trace-format.md for the record layout"


class MalformedSpec(MonitorError):
    """A spec file cannot be read by the monitor at the key named.

    Fix: correct the spec (docs/spec-format.md); ``ltlreact check`` gives more detail.
    """

    hint = "see docs/spec-format.md"


class FormulaError(MalformedSpec):
    """A formula of the spec does not parse or is not of the fragment's form.

    Fix: use Spot's syntax (``G F X U W R M & | ! -> <->``) or the paper's symbols.
    """


class RouteDisagreement(MonitorError):
    """INTERNAL ERROR: the Spot route and the own evaluator gave different verdicts.

    Fix: nothing on your side; report the formula and the trace (both in the
    message) to the ltlreact developers. Neither verdict can be trusted.
    """

    exit_code = 4  # docs/cli.md: 4 internal error (3 is an inconclusive verdict)
    hint = "this is a bug of the monitor: please report it with the trace and spec"
