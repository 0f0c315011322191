"""Fault injection at the output end: read-only folders, a full disk, ``--out`` below a file.

Every verb checks its output path before any work (ltlreact.fileio.check_output_dir)
and reports a failed write as a located error with exit 2, never a traceback. The
installed ``ltlreact`` runs as a subprocess, as a user would run it. A read-only
directory is a read-only tmpfs mount when the machine allows mounting (root in a
container that may mount), else a chmod 555 folder (which root ignores: skipped);
a full disk is a 64 KiB tmpfs, skipped where mounting is not allowed.
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from ltlreact.errors import OutputError
from ltlreact.fileio import check_output_dir, write_atomic

ROOT = Path(__file__).resolve().parent.parent
LTLREACT = str(Path(sys.executable).with_name("ltlreact"))
TINY = str(ROOT / "tests" / "data" / "fuzz_tiny.yaml")
SURV = str(ROOT / "examples" / "surveillance" / "spec.yaml")


def _mount_tmpfs(where: Path, options: str) -> bool:
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    where.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)],
                       capture_output=True)
    return r.returncode == 0


def _umount(where: Path) -> None:
    subprocess.run(["umount", "-l", str(where)], capture_output=True)


@pytest.fixture
def read_only_dir(tmp_path: Path) -> Iterator[Path]:
    d = tmp_path / "ro"
    if _mount_tmpfs(d, "size=1m,ro"):
        yield d
        _umount(d)
        return
    d.mkdir(exist_ok=True)
    d.chmod(0o555)
    try:
        probe = d / "probe"
        try:
            probe.write_text("x")
        except OSError:
            yield d
            return
        probe.unlink()
        pytest.skip("this user can write into a mode-555 folder (root) and may not mount a "
                    "read-only tmpfs")
    finally:
        d.chmod(0o755)


@pytest.fixture
def full_dir(tmp_path: Path) -> Iterator[Path]:
    d = tmp_path / "full"
    if not _mount_tmpfs(d, "size=64k"):
        pytest.skip("cannot mount a small tmpfs here (needs root and mount permission)")
    # fill it, leaving a few hundred bytes
    with open(d / "filler", "wb") as fh:
        try:
            fh.write(b"\0" * (1 << 20))
        except OSError:
            pass
    yield d
    _umount(d)


def _run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([LTLREACT, *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd or ROOT)


def _clean_error(r: subprocess.CompletedProcess[str], path: Path) -> None:
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    assert str(path) in r.stderr and "hint:" in r.stderr, r.stderr


VERBS = {
    "simulate": lambda spec, out: ["simulate", spec, "--out", str(out), "--steps", "50",
                                   "--workers", "0"],
    "fuzz": lambda spec, out: ["fuzz", spec, "--out", str(out), "--examples", "2",
                               "--no-progress"],
    "run": lambda spec, out: ["run", spec, "--out", str(out), "--workers", "0"],
    "report": lambda spec, out: ["report", str(ROOT / "examples"), "--out", str(out)],
    "bench": lambda spec, out: ["bench", "--quick", "--out", str(out), "--no-progress"],
}


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_a_read_only_output_directory_is_a_clean_error(verb: str, read_only_dir: Path) -> None:
    out = read_only_dir / "out"
    _clean_error(_run(*VERBS[verb](TINY, out)), out)


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_out_below_a_regular_file_is_a_clean_error(verb: str, tmp_path: Path) -> None:
    f = tmp_path / "afile"
    f.write_text("not a directory\n")
    r = _run(*VERBS[verb](TINY, f / "out"))
    _clean_error(r, f)
    assert "regular file" in r.stderr
    assert f.read_text() == "not a directory\n"


@pytest.mark.parametrize("verb", ["simulate", "fuzz"])
def test_a_full_disk_is_a_clean_error(verb: str, full_dir: Path) -> None:
    out = full_dir / "out"
    r = _run(*VERBS[verb](TINY, out))
    _clean_error(r, out)
    assert "free" in r.stderr or "ENOSPC" in r.stderr


def test_plan_plot_into_a_read_only_folder(read_only_dir: Path) -> None:
    png = read_only_dir / "plan.png"
    _clean_error(_run("plan", TINY, "--plot", str(png)), png.parent)


def test_enospc_during_a_write_keeps_the_old_file(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    target = write_atomic(tmp_path / "summary.json", "old\n")
    real = os.fsync

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OutputError, match="ENOSPC") as info:
        write_atomic(target, "new\n")
    monkeypatch.setattr(os, "fsync", real)
    assert info.value.exit_code == 2 and str(target) in str(info.value)
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]   # no temporary left


def test_dev_full_gives_enospc_as_an_output_error() -> None:
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    from ltlreact.fileio import output_errors
    with pytest.raises(OutputError, match="ENOSPC"):
        with output_errors("/dev/full"), open("/dev/full", "w") as fh:
            fh.write("x" * 10000)
            fh.flush()


def test_check_output_dir_space(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="bytes free"):
        check_output_dir(tmp_path / "o", need_bytes=1 << 62)
    assert check_output_dir(tmp_path / "o").is_dir()
