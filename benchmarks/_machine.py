"""Machine and version information for benchmark results (shared by every benchmark).

>>> info = machine_info()
>>> sorted(info)[:3]
['cores', 'cpu', 'date']
"""

from __future__ import annotations

import datetime
import os
import platform
import sys
from importlib import metadata
from typing import Any

__all__ = ["machine_info"]


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _version(pkg: str) -> str | None:
    try:
        return metadata.version(pkg)
    except metadata.PackageNotFoundError:
        return None


def machine_info(packages: tuple[str, ...] = ("numpy", "networkx", "PyYAML")) -> dict[str, Any]:
    """Return CPU model, core count, Python, Spot, ltlreact and package versions, and the date."""
    from ltlreact.logic.spot_adapter import spot_version as _spot_version

    spot_version = _spot_version()
    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "spot": spot_version,
        "ltlreact": _version("ltlreact"),
        "packages": {p: _version(p) for p in packages},
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }
