"""``python -m monitors TRACE --spec SPEC [--json]``: the monitor without the planner."""

from __future__ import annotations

import sys

from monitors.cli import main

if __name__ == "__main__":
    sys.exit(main())
