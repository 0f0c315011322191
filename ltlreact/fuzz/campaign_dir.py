"""A campaign directory is append-only and owned: ``DIR/manifest.json`` lists its files.

``ltlreact fuzz --out DIR`` writes only the files its manifest lists and
never deletes or overwrites a file it did not write (docs/fuzzing.md,
"The campaign directory"):

- a first run into a new or unrelated directory is run 1; files already there
  survive untouched, and a file in the way of one the campaign must write
  (``summary.json``, ``counterexample.yaml``, ... not in a manifest) is an
  error before any work starts;
- a rerun of the same campaign (same spec content, policy, schedule class,
  horizon and engine) is run N+1: it adds its files (``results/rN-*``,
  ``counterexamples/rN-*``, ``workers/rN-*``) next to the earlier ones and
  derives new seeds from ``--seed`` and N, so it explores new examples;
- a rerun with a different campaign is refused unless told ``fresh``, which
  deletes exactly the files the manifest lists (never the example database
  ``hypothesis/``, which a rerun uses to replay past failures first, and never
  a file the manifest does not list) and starts again at run 1;
- one campaign at a time: ``DIR/manifest.lock`` is held (``flock``) for the
  run, and a second campaign into the same directory is refused.

The manifest (``format: ltlreact-fuzz-campaign``, ``version: 1``) holds the
campaign's ``identity``, one record per ``runs`` entry (start and end time,
the configuration, examples, verdicts, counterexample, exit code) and the
sorted relative paths of every file (``files``) and directory (``dirs``) it
created. It is rewritten atomically after every finished example.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.fileio import check_output_dir, output_errors, write_atomic

__all__ = ["CampaignDir", "MANIFEST", "FORMAT", "identity_of"]

MANIFEST = "manifest.json"
LOCK = "manifest.lock"
FORMAT = "ltlreact-fuzz-campaign"
VERSION = 1
#: The files every run may (re)write under a fixed name: the latest run's summary and the
#: smallest counterexample of the latest run that found one.
FIXED = ("summary.json", "counterexample.yaml", "counterexample.json",
         "counterexample/trace.jsonl", "counterexample/planning.jsonl",
         "counterexample/events.jsonl", "counterexample/summary.json")
#: The folders a campaign writes into (the database's own layout is Hypothesis's).
FOLDERS = ("results", "counterexamples", "workers", "counterexample", "hypothesis")


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def identity_of(spec: str | Path, config: Mapping[str, Any]) -> dict[str, Any]:
    """Return what makes two runs the same campaign: the spec's content and the loop options."""
    try:
        digest = hashlib.sha256(Path(spec).read_bytes()).hexdigest()
    except OSError as exc:
        raise LtlreactError(f"cannot read the spec {spec}: {exc.strerror}",
                            hint="pass the path of a spec file") from None
    return {"spec_sha256": digest, **{k: config.get(k) for k in
                                      ("policy", "schedules", "steps", "max_steps", "engine",
                                       "plan_latency", "max_events")}}


class CampaignDir:
    """An open campaign directory: the manifest of this run and of the earlier ones."""

    def __init__(self, root: Path, doc: dict[str, Any], lock: Any) -> None:
        self.root = root
        self.doc = doc
        self._lock = lock
        self.files: set[str] = set(doc.get("files", ()))
        self.dirs: set[str] = set(doc.get("dirs", ()))

    # -- opening ---------------------------------------------------------------------------
    @classmethod
    def open(cls, root: str | Path, *, spec: str, identity: Mapping[str, Any],
             config: Mapping[str, Any], fresh: bool = False) -> CampaignDir:
        """Check, lock and open ``root`` for a new run; raise before any work when refused."""
        d = check_output_dir(root)
        lock = _lock(d)
        try:
            doc = _read_manifest(d)
            if doc is not None and fresh:
                _remove_listed(d, doc)
                doc = None
            elif doc is not None and doc.get("identity") != dict(identity):
                old, new = doc.get("identity", {}), dict(identity)
                diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
                raise LtlreactError(
                    f"--out {d} holds another campaign ({len(doc.get('runs', []))} run(s) of "
                    f"{doc.get('spec')}); this one differs in {', '.join(diff)}",
                    hint="pass --fresh to start it over (deletes only the files its "
                         "manifest.json lists; the example database is kept), or choose "
                         "another --out")
            listed = set(doc.get("files", ())) if doc else set()
            clash = [f for f in FIXED if (d / f).exists() and f not in listed]
            if doc is None and (d / MANIFEST).exists():  # pragma: no cover - removed above
                clash.append(MANIFEST)
            if clash:
                raise LtlreactError(
                    f"--out {d} has files that no ltlreact campaign manifest lists: "
                    f"{', '.join(clash)}; a campaign never overwrites or deletes a file it "
                    "did not write",
                    hint="move them away, or choose another --out (a campaign directory "
                         "written before manifests existed: start a new one)")
            if doc is None:
                doc = {"format": FORMAT, "version": VERSION, "spec": str(spec),
                       "identity": dict(identity), "runs": [], "files": [], "dirs": []}
            camp = cls(d, doc, lock)
            for folder in FOLDERS:
                camp.mkdir(folder)
            camp.files.add(LOCK)
            doc["runs"].append({"run": len(doc["runs"]) + 1, "started": _now(), "ended": None,
                                "config": dict(config)})
            camp.save()
            return camp
        except BaseException:
            lock.close()
            raise

    # -- this run ---------------------------------------------------------------------------
    @property
    def run(self) -> int:
        """Return this run's number (1 for the first run into the directory)."""
        return int(self.doc["runs"][-1]["run"])

    @property
    def prefix(self) -> str:
        """Return the prefix of this run's file names (``r1-``)."""
        return f"r{self.run}-"

    def mkdir(self, rel: str) -> Path:
        """Create ``root/rel`` if missing; list it as the campaign's when it created it."""
        p = self.root / rel
        if not p.is_dir():
            with output_errors(p, "creating a folder"):
                p.mkdir(parents=True, exist_ok=True)
            self.dirs.add(rel)
        return p

    def add(self, paths: Iterable[str | Path]) -> None:
        """List ``paths`` (absolute or relative to the root) as the campaign's own files."""
        for p in paths:
            q = Path(p)
            rel = q.relative_to(self.root) if q.is_absolute() or str(q).startswith(
                str(self.root)) else q
            self.files.add(rel.as_posix())

    def write(self, rel: str, text: str) -> Path:
        """Write ``root/rel`` atomically, after listing it (so a crash never orphans it)."""
        self.files.add(rel)
        return write_atomic(self.root / rel, text)

    def save(self) -> None:
        """Rewrite ``manifest.json`` atomically."""
        self.doc["files"] = sorted(self.files | {MANIFEST})
        self.doc["dirs"] = sorted(self.dirs)
        write_atomic(self.root / MANIFEST, json.dumps(self.doc, indent=1) + "\n")

    def finish(self, record: Mapping[str, Any]) -> None:
        """Record how this run ended, save the manifest and release the lock."""
        self.doc["runs"][-1].update({"ended": _now(), **record})
        try:
            self.save()
        finally:
            self.close()

    def close(self) -> None:
        """Release the directory's lock."""
        with contextlib.suppress(OSError):
            self._lock.close()


def _lock(d: Path) -> Any:
    import fcntl

    with output_errors(d / LOCK, "opening the lock file"):
        fh = open(d / LOCK, "a")  # noqa: SIM115 - held for the whole run
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        raise LtlreactError(f"--out {d} is in use by another campaign (it holds {d / LOCK})",
                            hint="wait for it to finish, or choose another --out") from None
    return fh


def _read_manifest(d: Path) -> dict[str, Any] | None:
    p = d / MANIFEST
    if not p.exists():
        return None
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise LtlreactError(f"{p} cannot be read as a campaign manifest ({exc})",
                            hint="choose another --out; ltlreact does not touch a directory "
                                 "whose manifest it cannot read") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise LtlreactError(f"{p} is not the manifest of an ltlreact fuzz campaign",
                            hint="choose another --out") from None
    return doc


def _remove_listed(d: Path, doc: Mapping[str, Any]) -> None:
    """Delete the files ``doc`` lists (not the database, not the lock) and its empty folders."""
    for rel in doc.get("files", ()):
        if rel in (LOCK,) or rel.startswith("hypothesis/") or ".." in Path(rel).parts:
            continue
        p = d / rel
        if p.is_file() or p.is_symlink():
            with output_errors(p, "removing a file of the earlier campaign"):
                p.unlink()
    for rel in sorted(doc.get("dirs", ()), key=lambda r: -len(Path(r).parts)):
        if rel == "hypothesis" or ".." in Path(rel).parts:
            continue
        with contextlib.suppress(OSError):
            os.rmdir(d / rel)  # only when empty: never a file the campaign did not write
