"""Ctrl-C that is never lost: a SIGINT handler that keeps asking until the campaign stops.

Python raises :class:`KeyboardInterrupt` wherever the main thread happens to
be when SIGINT arrives. Inside a garbage-collector callback (Hypothesis
installs one to time the collector) the exception is printed as "Exception
ignored" and dropped, and a campaign then ran its whole budget. The guard
records the request, raises, and until the campaign says it has stopped
(:meth:`InterruptGuard.honour`) raises again every ``repeat_s`` seconds from
a watchdog thread (:func:`_thread.interrupt_main`); the campaign's own loop
also calls :meth:`InterruptGuard.check` between and during examples.

A SIGINT ignored when the guard is entered (``nohup``, a background job of a
shell) stays ignored, and a guard entered outside the main thread does
nothing.
"""

from __future__ import annotations

import _thread
import signal
import threading
from types import FrameType, TracebackType
from typing import Any

__all__ = ["InterruptGuard"]


class InterruptGuard:
    """Turn SIGINT into a :class:`KeyboardInterrupt` that is raised until honoured."""

    def __init__(self, repeat_s: float = 0.25) -> None:
        self.repeat_s = repeat_s
        self.requested = threading.Event()
        self.honoured = False
        self._active = False
        self._previous: Any = None
        self._done = threading.Event()
        self._thread: threading.Thread | None = None

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is not threading.main_thread():
            return self
        if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
            return self
        self._previous = signal.signal(signal.SIGINT, self._handler)
        self._active = True
        self._thread = threading.Thread(target=self._watch, name="ltlreact-interrupt",
                                        daemon=True)
        self._thread.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._done.set()
        if self._active:
            signal.signal(signal.SIGINT, self._previous)
            self._active = False
        if self._thread is not None:
            self._thread.join(timeout=1)

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        self.requested.set()
        if not self.honoured:
            raise KeyboardInterrupt

    def _watch(self) -> None:
        while not self._done.wait(self.repeat_s):
            if self.requested.is_set() and not self.honoured:
                _thread.interrupt_main(signal.SIGINT)

    def check(self) -> None:
        """Raise :class:`KeyboardInterrupt` when an interrupt is pending and not yet honoured."""
        if self.requested.is_set() and not self.honoured:
            raise KeyboardInterrupt

    def honour(self) -> None:
        """Say that the interrupt was seen: no more :class:`KeyboardInterrupt` is raised."""
        self.honoured = True
