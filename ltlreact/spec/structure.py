"""Mapping loaded YAML onto the spec models, with every error located.

:func:`structure` checks plain data against a model's declared fields
(:func:`ltlreact.spec.fields.check_data`) and records each issue as a located
error: an unknown key at the key (with the keys allowed in that mapping and
a did-you-mean), a missing key at its parent, a bad value at the value
(saying what the key takes).
"""

from __future__ import annotations

from typing import Any

from ltlreact.spec.collector import Collector, did_you_mean
from ltlreact.spec.fields import Issue, check_data
from ltlreact.spec.yamlloc import KeyPath, format_path

__all__ = ["structure"]


def structure(ctx: Collector, data: Any, model: type, root: KeyPath = ()) -> Any:
    """Check ``data`` against ``model``; record errors; return the model or None."""
    if not isinstance(data, dict):
        ctx.err(root, "the document must be a mapping of keys (workspace, robots, ...)"
                if not root else "expected a mapping here",
                "see docs/spec-format.md for the layout of a spec file")
        return None
    got, found = check_data(model, data, root)
    for issue in found:
        _record(ctx, issue)
    return got


def _record(ctx: Collector, issue: Issue) -> None:
    """Record ``issue`` as a located error."""
    path = issue.path
    if issue.kind == "unknown":
        allowed = list(issue.allowed)
        ctx.err(path, f"unknown key {path[-1]!r}",
                did_you_mean(str(path[-1]), allowed,
                             f"allowed keys here: {', '.join(allowed)}" if allowed
                             else "remove it or check its spelling"), at_key=True)
    elif issue.kind == "missing":
        parent = path[:-1]
        ctx.err(parent, f"missing key {path[-1]!r}"
                + (f" in {format_path(parent)}" if parent else ""),
                "add it; see docs/spec-format.md", at_key=True)
    else:
        ctx.err(path, issue.message, "see docs/spec-format.md for what this key takes")
