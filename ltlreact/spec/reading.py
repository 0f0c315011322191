"""Reading spec and event files within the size bound, as UTF-8 text.

>>> digest(b"")[:12]
'e3b0c44298fc'
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from ltlreact.errors import Location, SpecError
from ltlreact.spec.limits import Limits

__all__ = ["digest", "read_file"]


def digest(data: bytes) -> str:
    """Return the SHA-256 of ``data`` in hex (a spec's ``sha256``)."""
    return hashlib.sha256(data).hexdigest()


def read_file(path: Path, lim: Limits) -> tuple[str, bytes]:
    """Return the text and bytes of ``path``; raise a located SpecError if unreadable."""
    where = Location(file=str(path))
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}", hint="check the path",
                        location=where) from None
    if size > lim.max_bytes:
        raise SpecError(f"the file has {size} bytes, over the limit of {lim.max_bytes}",
                        hint="split it", location=where)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}", hint="check the path",
                        location=where) from None
    try:
        return data.decode("utf-8"), data
    except UnicodeDecodeError as exc:
        raise SpecError(f"the file is not UTF-8 text (byte {exc.start})",
                        hint="save it as UTF-8", location=where) from None
