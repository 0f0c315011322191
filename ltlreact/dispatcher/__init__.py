"""The dispatcher: collision-free, timed execution of the manager's plans.

Holds :class:`Dispatcher` (waypoints, windowed cooperative A*, priorities,
deadlock and fault records), :class:`GroupTrack` (one group's plan and
cursor) and ``FAULT`` (the record type of a dispatcher fault). See
:mod:`ltlreact.dispatcher.core` and docs/closed-loop.md.

May import: ``ltlreact.errors`` and ``ltlreact.ts``.
"""

from __future__ import annotations

from ltlreact.dispatcher.core import FAULT, Dispatcher, GroupTrack

__all__ = ["FAULT", "Dispatcher", "GroupTrack"]
