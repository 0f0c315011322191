"""The dispatcher: collision-free, timed execution of the manager's plans.

See :mod:`ltlreact.dispatcher.core` and docs/closed-loop.md.
"""

from __future__ import annotations

from ltlreact.dispatcher.core import FAULT, Dispatcher, GroupTrack

__all__ = ["FAULT", "Dispatcher", "GroupTrack"]
