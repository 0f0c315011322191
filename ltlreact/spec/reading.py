"""Reading spec and event files within the size bound, as UTF-8 text.

The read itself is bounded (a file under ``/proc`` reports size 0 and may be
endless), and a file that is not UTF-8 is reported at the line and column of
its first bad byte.

>>> digest(b"")[:12]
'e3b0c44298fc'
>>> undecodable_at(b"ok\\nab\\xff")
(2, 3)
"""

from __future__ import annotations

from pathlib import Path

from ltlreact.errors import Location, SpecError
from ltlreact.fileio import sha256_hex
from ltlreact.spec.limits import Limits

__all__ = ["digest", "read_file", "undecodable_at"]


def digest(data: bytes) -> str:
    """Return the SHA-256 of ``data`` in hex (a spec's ``sha256``)."""
    return sha256_hex(data)


def undecodable_at(data: bytes) -> tuple[int, int] | None:
    """Return the 1-based line and column (in characters) of the first non-UTF-8 byte."""
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        head = data[:exc.start]
        line_start = head.rfind(b"\n") + 1
        column = len(head[line_start:].decode("utf-8", "replace")) + 1
        return head.count(b"\n") + 1, column
    return None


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
        with path.open("rb") as fh:
            data = fh.read(lim.max_bytes + 1)
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}", hint="check the path",
                        location=where) from None
    if len(data) > lim.max_bytes:
        raise SpecError(f"the file has more than {lim.max_bytes} bytes",
                        hint="split it", location=where)
    try:
        return data.decode("utf-8"), data
    except UnicodeDecodeError as exc:
        line, column = undecodable_at(data) or (1, 1)
        raise SpecError(f"the file is not UTF-8 text (byte {exc.start}: "
                        f"0x{data[exc.start]:02x})", hint="save it as UTF-8",
                        location=Location(file=str(path), line=line, column=column)) from None
