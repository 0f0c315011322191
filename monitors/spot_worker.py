"""``python -m monitors.spot_worker``: the Spot route in a child process (monitors.routes).

Reads the pickled jobs from its parent on stdin and writes one JSON line per
verdict, then ``{"done": true}`` (or why it stopped). Started and killed by
:func:`monitors.routes.run_spot`; not a command for users.
"""

from __future__ import annotations

import sys

from monitors.routes import _worker_main

__all__: list[str] = []

if __name__ == "__main__":
    sys.exit(_worker_main())
