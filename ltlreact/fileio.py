"""Output files: atomic writes, and one check of every output path before work starts.

Every output of ltlreact (run directories, fuzz results, reports, benchmark
JSON) goes through :func:`write_atomic`: the text is written to a temporary
file in the same folder, flushed to disk, given the permissions a plain
``open(path, "w")`` would have (``0o666`` less the umask), and renamed over
the target, so an interrupted run leaves either the old file or the new one.

Every verb that writes calls :func:`check_output_dir` (or
:func:`check_output_file` for a single file such as ``plan --plot FILE``)
before any work starts: the path must be, or be creatable as, a directory
(no regular file on the way), writable (a probe file is written, synced and
removed, which also catches a read-only mount and a full disk when running as
root) and hold at least ``need_bytes`` free. A write that fails later, during
the run, raises :class:`~ltlreact.errors.OutputError` naming the path, what
failed and what to do (:func:`output_errors`); the files already written are
left as they are.

>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_atomic(d / "out" / "a.txt", "hello\\n").read_text()
'hello\\n'
>>> check_output_dir(d / "out" / "a.txt")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ltlreact.errors.OutputError: output directory ...a.txt: ...a.txt is a regular file, not a directory
  hint: choose another output directory (--out)
"""

from __future__ import annotations

import errno as _errno
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ltlreact.errors import OutputError

__all__ = ["write_atomic", "write_bytes_atomic", "check_output_dir", "check_output_file",
           "output_errors", "output_error", "sha256_hex", "FIRST_FILES_BYTES"]

#: Free space :func:`check_output_dir` asks for by default: room for the first files
#: (a summary, the first records) of any verb.
FIRST_FILES_BYTES = 1 << 20
#: Bytes the writability probe writes (so a full disk fails the probe itself).
_PROBE_BYTES = 4096


def sha256_hex(data: bytes) -> str:
    """Return the SHA-256 of ``data`` in hex (names of cache entries, digests of spec files).

    CPython's built-in SHA-256 module, where there is one: :mod:`hashlib`
    loads OpenSSL's libcrypto first, about 3 ms of every process's start.

    >>> sha256_hex(b"abc")[:16]
    'ba7816bf8f01cfea'
    """
    try:
        from _sha256 import sha256  # type: ignore[import-not-found]  # CPython <= 3.11
    except ImportError:
        try:
            from _sha2 import sha256  # type: ignore[import-not-found,no-redef]  # 3.12 on
        except ImportError:
            from hashlib import sha256  # type: ignore[assignment]
    return str(sha256(data).hexdigest())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _what_to_do(code: int | None, flag: str) -> str:
    if code in (_errno.ENOSPC, _errno.EDQUOT):
        return f"free space on that device, or choose an output directory ({flag}) on another"
    if code in (_errno.EROFS, _errno.EACCES, _errno.EPERM):
        return f"choose a writable output directory ({flag}), or fix its permissions"
    if code in (_errno.ENOTDIR, _errno.EEXIST, _errno.EISDIR):
        return f"choose another output path ({flag}): a regular file is in the way"
    if code == _errno.ENAMETOOLONG:
        return f"choose a shorter output path ({flag})"
    return f"check the output path ({flag}) and the device it is on"


def output_error(exc: OSError, path: str | Path, action: str,
                 flag: str = "--out") -> OutputError:
    """Return the located :class:`OutputError` for ``exc`` raised while ``action`` ``path``.

    >>> import errno
    >>> e = output_error(OSError(errno.ENOSPC, "No space left on device"), "o/t.json",
    ...                  "writing")
    >>> print(e.message.replace("; ", ";\\n"))
    cannot write o/t.json: writing failed: No space left on device (ENOSPC);
    the files written before are kept
    >>> e.hint, e.exit_code
    ('free space on that device, or choose an output directory (--out) on another', 2)
    """
    if isinstance(exc, OutputError):
        return exc
    name = _errno.errorcode.get(exc.errno or 0, "")
    why = exc.strerror or str(exc)
    return OutputError(f"cannot write {path}: {action} failed: {why}"
                       + (f" ({name})" if name else "")
                       + "; the files written before are kept",
                       hint=_what_to_do(exc.errno, flag), errno=exc.errno,
                       filename=str(path), strerror=exc.strerror)


@contextmanager
def output_errors(path: str | Path, action: str = "writing",
                  flag: str = "--out") -> Iterator[None]:
    """Turn an :class:`OSError` raised in the block into a located :class:`OutputError`."""
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        raise output_error(exc, getattr(exc, "filename", None) or path, action, flag) from None


def write_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename; return the path.

    A failure (read-only folder, full disk, a file in the way) raises
    :class:`~ltlreact.errors.OutputError` and leaves ``path`` as it was.
    """
    return _write(Path(path), text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes, *, durable: bool = True) -> Path:
    """Write ``data`` to ``path`` like :func:`write_atomic`; return the path.

    ``durable=False`` skips the flush to disk (about a millisecond a file): for
    a cache whose reader checks every entry, where a file a crash leaves
    empty or partial is a miss, never a wrong answer.
    """
    return _write(Path(path), data, durable=durable)


def _write(p: Path, data: bytes, *, durable: bool = True) -> Path:
    import tempfile  # only where a file is written (its import is 3 ms of every start)

    tmp: str | None = None
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException as exc:
        if tmp is not None and os.path.exists(tmp):
            try:
                os.unlink(tmp)
            except OSError:  # pragma: no cover - the folder went away too
                pass
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise output_error(exc, p, "writing") from None
        raise
    return p


def _blocking_file(p: Path) -> Path | None:
    """Return the first existing component of ``p`` (or ``p``) that is not a directory."""
    for anc in (p, *p.parents):
        try:
            if anc.exists():
                return None if anc.is_dir() else anc
        except OSError:
            return anc
    return None


def check_output_dir(path: str | Path, *, need_bytes: int = FIRST_FILES_BYTES,
                     flag: str = "--out", what: str = "output directory") -> Path:
    """Make sure ``path`` is a writable directory with ``need_bytes`` free; return it.

    Creates the directory (and its parents) when missing. Raises
    :class:`~ltlreact.errors.OutputError` with the path, what failed and what
    to do: a regular file on the way, no permission or a read-only file system
    (a probe file could not be written), or too little space.
    """
    p = Path(path)
    block = _blocking_file(p)
    if block is not None:
        where = f"{block} is a regular file, not a directory" if block == p else \
            f"{block} is a regular file, so nothing can be created below it"
        raise OutputError(f"{what} {p}: {where}",
                          hint=f"choose another output directory ({flag})",
                          errno=_errno.ENOTDIR, filename=str(p))
    with output_errors(p, "creating the directory", flag):
        p.mkdir(parents=True, exist_ok=True)
    import tempfile

    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".ltlreact-probe.", suffix=".tmp", dir=p)
        with os.fdopen(fd, "wb") as fh:
            fh.write(b"\0" * _PROBE_BYTES)
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as exc:
        raise output_error(exc, p, "a test write into the directory", flag) from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    try:
        st = os.statvfs(p)
        free = st.f_bavail * st.f_frsize
    except (OSError, AttributeError):  # pragma: no cover - no statvfs
        return p
    if free < need_bytes:
        raise OutputError(f"{what} {p}: only {free} bytes free on its device, and the first "
                          f"files need about {need_bytes}",
                          hint=_what_to_do(_errno.ENOSPC, flag), errno=_errno.ENOSPC,
                          filename=str(p))
    return p


def check_output_file(path: str | Path, *, need_bytes: int = FIRST_FILES_BYTES,
                      flag: str = "--out") -> Path:
    """Make sure the file ``path`` can be written: its folder exists and passes
    :func:`check_output_dir`, and ``path`` is not a directory or a read-only file."""
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"output file {p} is a directory", errno=_errno.EISDIR,
                          hint=f"name a file ({flag} FILE), not a directory", filename=str(p))
    folder = p.parent
    if not folder.exists() and _blocking_file(folder) is None:
        raise OutputError(f"{flag} {p}: the folder {folder} does not exist",
                          hint="create it first, or write the file elsewhere",
                          errno=_errno.ENOENT, filename=str(p))
    check_output_dir(folder, need_bytes=need_bytes, flag=flag, what="output folder")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"output file {p} exists and is not writable", errno=_errno.EACCES,
                          hint=_what_to_do(_errno.EACCES, flag), filename=str(p))
    return p
