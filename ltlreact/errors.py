"""The exceptions of ltlreact, one hierarchy under :class:`LtlreactError`.

Every error says what went wrong, where (file, line, column, key path when
known) and how to fix it. The CLI prints ``str(error)`` and exits; no
traceback reaches a user for an error of this hierarchy.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "Location",
    "LtlreactError",
    "SpecError",
    "SpecErrors",
    "NotInFragment",
    "FormulaSyntaxError",
    "SpotMissing",
    "TranslationLimit",
    "InternalError",
    "NoPlan",
    "PlannerLimit",
    "NotApplicable",
    "ReportInputError",
    "OutputError",
]


@dataclass(frozen=True)
class Location:
    """Where in a file something is: 1-based line and column, and key path."""

    file: str | None = None
    line: int | None = None
    column: int | None = None
    path: str | None = None

    def __str__(self) -> str:
        parts = []
        if self.file:
            parts.append(self.file)
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        where = ":".join(parts)
        if self.path:
            where = f"{where}: {self.path}" if where else self.path
        return where


class LtlreactError(Exception):
    """Base class of every error ltlreact raises on purpose.

    Fix: read the message; it names the input at fault and what to change.
    """

    hint: str | None = None
    #: The command line's exit code for this error (docs/cli.md): 2, an input or usage
    #: error, unless the error is a negative result (1) or a fault of ltlreact (4).
    exit_code: int = 2

    def __init__(self, message: str, *, hint: str | None = None,
                 location: Location | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint if hint is not None else type(self).hint
        self.location = location

    def __str__(self) -> str:
        where = f"{self.location}: " if self.location and str(self.location) else ""
        text = f"{where}{self.message}"
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class SpecError(LtlreactError):
    """A spec file is invalid at one location.

    Fix: edit the spec at the file, line and key named in the message.
    """


class SpecErrors(LtlreactError):
    """Several :class:`SpecError` found in one spec file, reported together."""

    def __init__(self, errors: list[SpecError]) -> None:
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors) or "invalid spec")

    def __str__(self) -> str:
        return "\n".join(str(e) for e in self.errors)


class FormulaSyntaxError(SpecError):
    """A formula does not parse.

    Fix: use Spot's LTL syntax (``G``, ``F``, ``X``, ``U``, ``W``, ``&``, ``|``,
    ``!``, ``->``) or the paper's symbols; quote names that start with F, G or X.
    """


class NotInFragment(SpecError):
    """A query is not of the fragment's form ``G(psi -> F(phi W !psi))``.

    Fix: give ``when:`` (a Boolean condition on sensors) and ``then:`` (an LTL
    formula on robot propositions) instead of a whole formula.
    """


class SpotMissing(LtlreactError):
    """Spot's Python bindings cannot be imported.

    Fix: ``pip install spottl`` (prebuilt Spot for CPython 3.10-3.13 on
    manylinux x86_64), or build Spot from source with ``--enable-python``;
    see docs/install.md.
    """

    hint = ("install Spot's Python bindings: `pip install spottl`, or build Spot "
            "with --enable-python (docs/install.md)")


class TranslationLimit(LtlreactError):
    """Spot's LTL-to-Büchi translation ran past its time or size limit.

    Fix: split the query into smaller ones, or raise the limit
    (``--translate-timeout``).
    """

    exit_code = 1


class NoPlan(LtlreactError):
    """No run of the robots' joint transition system satisfies the formula.

    Fix: the message names the queries whose conjunction has no run and why
    (for instance a proposition that no robot serving it can reach).
    """

    exit_code = 1

    def __init__(self, message: str, *, queries: tuple[str, ...] = (),
                 hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.queries = queries


class PlannerLimit(LtlreactError):
    """The planner hit a configured bound (product states, time) before proving a plan.

    Fix: raise the bound (``--max-states``, ``--time-limit``), or use the
    ``fast`` engine. ``best`` holds the best plan found so far, if any, with its
    proven lower bound.
    """

    exit_code = 1

    def __init__(self, message: str, *, best: object | None = None,
                 hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.best = best


class NotApplicable(LtlreactError):
    """A planning method's preconditions do not hold for this problem.

    The ``fast`` engine catches it and tries its next method; it reaches a
    caller only when a test restricts the portfolio. Fix: let the portfolio
    choose (``methods`` left at its default), or use ``engine="exact"``.
    """


class InternalError(LtlreactError):
    """ltlreact failed where it should not: a worker crashed, two checks that must agree differ.

    Fix: none on your side; report it with the command and its input.
    """

    exit_code = 4
    hint = "this is a bug of ltlreact: please report it with the command and its input"


class ReportInputError(LtlreactError):
    """A run, fuzz or benchmark directory given to ``ltlreact report`` cannot be read.

    Fix: pass a directory written by ``ltlreact run``/``simulate`` (trace.jsonl,
    summary.json, ...), ``ltlreact fuzz`` or a benchmark; see docs/report.md.
    """

    exit_code = 2


class OutputError(LtlreactError, OSError):
    """An output path cannot be written: not a directory, read-only, no space left.

    Raised before any work starts (:func:`ltlreact.fileio.check_output_dir`) or
    when a write fails during a run; what was written before is left intact.
    It is also an :class:`OSError` (``errno``, ``filename``), so code that
    tolerates a failed write keeps doing so. Fix: the message names the path
    and what failed: choose another ``--out``, free space, or fix permissions.
    """

    exit_code = 2

    def __init__(self, message: str, *, hint: str | None = None, errno: int | None = None,
                 filename: str | None = None, strerror: str | None = None) -> None:
        LtlreactError.__init__(self, message, hint=hint)
        self.errno = errno
        self.filename = filename
        self.strerror = strerror

    def __str__(self) -> str:
        return LtlreactError.__str__(self)
