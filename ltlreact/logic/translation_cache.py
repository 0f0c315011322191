"""An on-disk cache of Spot's translations, per formula text, options and Spot version.

It also keeps Spot's yes/no answers that the planner asks in every process
(``are_equivalent(f, X f)``: is the formula prefix-independent?), keyed the
same way by the question, Spot's version and the formulas' texts.

A process that plans one spec (``ltlreact plan`` called from a script) would
otherwise pay Spot's translation of the same formulas on every call. The
Spot adapter (:mod:`ltlreact.logic.spot_adapter`) asks this module before it
translates and stores what it translated; this module never imports Spot.

Where: ``$LTLREACT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/ltlreact``, else
``~/.cache/ltlreact``; the entries are under ``translations/`` there, and
Spot's answers about formula texts (:func:`~ltlreact.logic.spot_adapter.atoms`,
``canonical``, ...; with its version per installed files) under ``facts/``,
so that a process whose every answer is cached never loads Spot.
``LTLREACT_NO_CACHE=1`` turns the cache off (nothing read, nothing written).

How it stays correct:

* the key is the format version, the kind of automaton, the translation
  options, Spot's version and the exact formula text; an entry's file name is
  the SHA-256 of the key, and the entry holds the key itself, which is
  compared on reading (a collision or a stale file is a miss);
* entries are written through a temporary file and a rename
  (:func:`ltlreact.fileio.write_bytes_atomic`), so a reader, in this or a
  concurrent process, sees a whole entry or none; two processes storing the
  same entry write the same bytes;
* an entry that does not parse, has another format or another key, or whose
  automaton is malformed is ignored (a miss) and is overwritten by the next
  store; so entries are not flushed to disk one by one (a millisecond each):
  one that a crash leaves empty or partial is such a miss;
* the folder is bounded (:data:`MAX_BYTES`, ``$LTLREACT_CACHE_MAX_MB``; counted as
  the entries take on disk, whole blocks, since most answers are far smaller
  than one): after
  a store that takes it past the bound, the least recently used entries (a
  hit refreshes an entry's modification time) are removed down to 3/4 of it;
* any file-system failure (read-only home, full disk) makes the cache a
  no-op for that call: it never fails a translation.

>>> import tempfile
>>> from ltlreact.logic.buchi import Buchi, BuchiEdge
>>> where = TranslationCache(Path(tempfile.mkdtemp()))
>>> b = Buchi(formula="GFa", aps=frozenset({"a"}), init=0, edges=((
...     BuchiEdge(dst=0, guard=((frozenset({"a"}), frozenset()),), accepting=True),
...     BuchiEdge(dst=0, guard=((frozenset(), frozenset({"a"})),), accepting=False)),))
>>> where.load_buchi("2.13", "opts", "GF a") is None
True
>>> where.store_buchi("2.13", "opts", "GF a", b)
>>> where.load_buchi("2.13", "opts", "GF a") == b, where.load_buchi("2.14", "opts", "GF a")
(True, None)
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from ltlreact.errors import LtlreactError
from ltlreact.fileio import sha256_hex, write_bytes_atomic
from ltlreact.logic.buchi import Buchi, BuchiEdge, Cube, Guard

__all__ = ["FORMAT", "MAX_BYTES", "TranslationCache", "default_cache", "cache_root",
           "module_fingerprint"]

#: Version of the entry format; an entry of another format is a miss.
FORMAT = 1
#: Default bound on the bytes of all entries (``$LTLREACT_CACHE_MAX_MB`` overrides it).
MAX_BYTES = 64 << 20

T = TypeVar("T")

#: Per folder: its entries' bytes as this process last counted them (see ``evict``).
_TOTALS: dict[Path, int] = {}


def cache_root(env: dict[str, str] | None = None) -> Path | None:
    """Return the cache folder the environment selects, or None when the cache is off.

    >>> cache_root({"LTLREACT_NO_CACHE": "1"}) is None
    True
    >>> str(cache_root({"LTLREACT_CACHE_DIR": "/tmp/c"}))
    '/tmp/c'
    >>> str(cache_root({"XDG_CACHE_HOME": "/x", "HOME": "/h"}))
    '/x/ltlreact'
    >>> str(cache_root({"HOME": "/h"}))
    '/h/.cache/ltlreact'
    """
    e = os.environ if env is None else env
    if e.get("LTLREACT_NO_CACHE", "").strip() not in ("", "0"):
        return None
    if e.get("LTLREACT_CACHE_DIR"):
        return Path(e["LTLREACT_CACHE_DIR"])
    if e.get("XDG_CACHE_HOME"):
        return Path(e["XDG_CACHE_HOME"]) / "ltlreact"
    home = e.get("HOME")
    if not home:
        return None
    return Path(home) / ".cache" / "ltlreact"


def _max_bytes(env: dict[str, str] | None = None) -> int:
    e = os.environ if env is None else env
    text = e.get("LTLREACT_CACHE_MAX_MB", "").strip()
    try:
        mb = float(text) if text else None
    except ValueError:
        mb = None
    return MAX_BYTES if mb is None or mb < 0 else int(mb * (1 << 20))


def _guard_out(g: Guard) -> list[list[list[str]]]:
    return [[sorted(pos), sorted(neg)] for pos, neg in g]


def _guard_in(data: Any) -> Guard:
    cubes: list[Cube] = []
    for pos, neg in data:
        if not all(isinstance(x, str) for x in (*pos, *neg)):
            raise ValueError("a guard names a non-string proposition")
        cubes.append((frozenset(pos), frozenset(neg)))
    return tuple(cubes)


def buchi_to_json(b: Buchi) -> dict[str, Any]:
    """Return ``b`` as JSON data (read back by :func:`buchi_from_json`)."""
    return {"formula": b.formula, "aps": sorted(b.aps), "init": b.init,
            "degeneralization": b.degeneralization,
            "edges": [[[e.dst, _guard_out(e.guard), e.accepting] for e in es]
                      for es in b.edges]}


def _state(x: Any, n: int) -> int:
    if not isinstance(x, int) or isinstance(x, bool) or not 0 <= x < n:
        raise ValueError(f"state {x!r} is not one of 0..{n - 1}")
    return x


def buchi_from_json(data: dict[str, Any]) -> Buchi:
    """Return the :class:`Buchi` of :func:`buchi_to_json`'s data; ValueError if malformed."""
    n = len(data["edges"])
    edges = tuple(tuple(BuchiEdge(dst=_state(dst, n), guard=_guard_in(g), accepting=bool(acc))
                        for dst, g, acc in es) for es in data["edges"])
    if not isinstance(data["formula"], str) or data["degeneralization"] not in (
            "subset", "ordered"):
        raise ValueError("malformed automaton header")
    return Buchi(formula=data["formula"], aps=frozenset(str(a) for a in data["aps"]),
                 init=_state(data["init"], n), edges=edges,
                 degeneralization=data["degeneralization"])


def _boolean(x: Any) -> bool:
    if not isinstance(x, bool):
        raise ValueError(f"{x!r} is not a yes/no answer")
    return x


@dataclass(frozen=True)
class TranslationCache:
    """The translation entries under ``root / "translations"``, bounded by ``max_bytes``."""

    root: Path
    max_bytes: int = MAX_BYTES
    #: the folder under ``root``: ``translations`` (automata, yes/no answers) or ``facts``
    #: (Spot's answers about formula texts, and its version per installed files)
    name: str = "translations"

    @property
    def folder(self) -> Path:
        """Return the folder that holds the entries."""
        return self.root / self.name

    def _path(self, key: list[Any]) -> Path:
        digest = sha256_hex(json.dumps(key, ensure_ascii=False).encode("utf-8"))
        return self.folder / f"{digest}.json"

    def load(self, key: list[Any], decode: Callable[[Any], T]) -> T | None:
        """Return the decoded entry of ``key``, or None (missing, corrupted, or another key)."""
        path = self._path(key)
        try:
            raw = path.read_bytes()
        except OSError:
            return None
        try:
            entry = json.loads(raw.decode("utf-8"))
            if entry["format"] != FORMAT or entry["key"] != key:
                return None
            value = decode(entry["value"])
        except (ValueError, KeyError, TypeError, IndexError, UnicodeDecodeError):
            return None
        try:
            os.utime(path)  # least recently used goes first
        except OSError:
            pass
        return value

    def store(self, key: list[Any], value: Any) -> None:
        """Write the entry of ``key`` (JSON data ``value``) atomically, then keep the bound."""
        data = json.dumps({"format": FORMAT, "key": key, "value": value},
                          ensure_ascii=False, separators=(",", ":")).encode("utf-8")
        if len(data) > self.max_bytes:
            return
        try:
            write_bytes_atomic(self._path(key), data, durable=False)   # a torn entry is a miss
        except (OSError, LtlreactError):
            return
        # the folder's bytes as this process last counted them, plus what it stored since
        # (an overwritten entry counts twice: the estimate only errs high, then is counted
        # again); counting every entry at every store made a store O(entries)
        seen = _TOTALS.get(self.folder)
        used = _on_disk(len(data))
        if seen is None or seen + used > self.max_bytes:
            self.evict()
        else:
            _TOTALS[self.folder] = seen + used

    def evict(self) -> None:
        """Remove least recently used entries while the folder is over its bound (to 3/4).

        Run at a process's first store in the folder, and whenever its count
        of the folder's bytes would pass the bound (entries that other
        processes store meanwhile are counted at the next run).
        """
        _TOTALS.pop(self.folder, None)
        entries = []
        total = 0
        try:
            with os.scandir(self.folder) as it:
                for de in it:
                    if not de.name.endswith(".json"):
                        continue
                    try:
                        st = de.stat()
                    except OSError:
                        continue
                    # what the entry takes on disk: a 200-byte answer still holds a block
                    size = max(st.st_size, getattr(st, "st_blocks", 0) * 512)
                    entries.append((st.st_mtime, de.name, size))
                    total += size
        except OSError:
            return
        if total > self.max_bytes:
            for _, name, size in sorted(entries):
                if total <= self.max_bytes * 3 // 4:
                    break
                try:
                    os.unlink(self.folder / name)
                except OSError:
                    pass
                total -= size
        _TOTALS[self.folder] = total

    def load_answer(self, spot_version: str, question: str, texts: list[str]) -> bool | None:
        """Return the cached yes/no answer of Spot to ``question`` on ``texts``, or None.

        >>> import tempfile
        >>> where = TranslationCache(Path(tempfile.mkdtemp()))
        >>> where.store_answer("2.13", "equivalent", ["a", "!!a"], True)
        >>> where.load_answer("2.13", "equivalent", ["a", "!!a"])
        True
        >>> where.load_answer("2.13", "equivalent", ["!!a", "a"]) is None
        True
        """
        return self.load(["answer", question, spot_version, *texts], _boolean)

    def store_answer(self, spot_version: str, question: str, texts: list[str],
                     answer: bool) -> None:
        """Store Spot's yes/no ``answer`` to ``question`` on ``texts``."""
        self.store(["answer", question, spot_version, *texts], bool(answer))

    def load_fact(self, spot_version: str, question: str, text: str,
                  decode: Callable[[Any], Any]) -> tuple[Any] | None:
        """Return ``(answer,)`` of Spot to ``question`` on formula ``text``, or None.

        ``decode`` reads the stored JSON data back (ValueError: a miss). The
        answer sits in a 1-tuple because None is an answer too.

        >>> import tempfile
        >>> where = TranslationCache(Path(tempfile.mkdtemp()))
        >>> where.store_fact("2.13", "atoms", "a U b", ["a", "b"])
        >>> where.load_fact("2.13", "atoms", "a U b", frozenset) == (frozenset({"a", "b"}),)
        True
        >>> where.load_fact("2.13", "atoms", "a U c", frozenset) is None
        True
        """
        return self.load(["fact", question, spot_version, text], lambda v: (decode(v),))

    def store_fact(self, spot_version: str, question: str, text: str, value: Any) -> None:
        """Store Spot's answer (JSON data ``value``) to ``question`` on formula ``text``."""
        self.store(["fact", question, spot_version, text], value)

    def load_spot_version(self, fingerprint: str) -> str | None:
        """Return the Spot version last seen with the installed files' ``fingerprint``."""
        return self.load(["spot-version", fingerprint], _version)

    def store_spot_version(self, fingerprint: str, version: str) -> None:
        """Note that the installed Spot files with ``fingerprint`` are Spot ``version``."""
        self.store(["spot-version", fingerprint], version)

    def load_buchi(self, spot_version: str, options: str, text: str) -> Buchi | None:
        """Return the cached Büchi automaton of ``text``, or None."""
        return self.load(["buchi", options, spot_version, text], buchi_from_json)

    def store_buchi(self, spot_version: str, options: str, text: str, b: Buchi) -> None:
        """Store the Büchi automaton ``b`` of ``text``."""
        self.store(["buchi", options, spot_version, text], buchi_to_json(b))


def _on_disk(n: int) -> int:
    """Return the bytes an entry of ``n`` bytes takes on disk (whole 4 KiB blocks)."""
    return max(4096, -(-n // 4096) * 4096)


def _version(x: Any) -> str:
    if not isinstance(x, str) or not x:
        raise ValueError(f"{x!r} is not a version")
    return x


def module_fingerprint(names: tuple[str, ...]) -> str | None:
    """Return a fingerprint of the installed files of the top-level modules ``names``.

    Their paths, sizes and modification times (with nanoseconds), found
    without importing them (:func:`importlib.util.find_spec`): installing or
    rebuilding any of them changes it. None when one is not installed or
    its files cannot be read.

    >>> module_fingerprint(("json",)) == module_fingerprint(("json",))
    True
    >>> module_fingerprint(("no_such_module_here",)) is None
    True
    """
    import importlib.util

    parts: list[Any] = []
    for name in names:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            return None
        if spec is None or spec.origin is None:
            return None
        files = [spec.origin]
        for where in spec.submodule_search_locations or ():
            try:
                with os.scandir(where) as it:
                    files += sorted(de.path for de in it if de.is_file())
            except OSError:
                return None
        for f in files:
            try:
                st = os.stat(f)
            except OSError:
                return None
            parts.append([f, st.st_size, st.st_mtime_ns])
    return sha256_hex(json.dumps(parts).encode("utf-8"))


def default_cache(name: str = "translations") -> TranslationCache | None:
    """Return the cache folder ``name`` the environment selects (read at each call), or None.

    None when the cache is off. Each folder is bounded on its own.
    """
    root = cache_root()
    return None if root is None else TranslationCache(root, _max_bytes(), name)
