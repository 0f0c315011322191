"""A spec cannot make ltlreact read a file outside its folder, nor echo a file's content."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ltlreact.checking import check_file
from ltlreact.spec import Limits

ROOT = Path(__file__).resolve().parent.parent
EXE = Path(sys.executable).with_name("ltlreact")
SECRET = "root:*:20228:0:99999:7:::"


def _spec(folder: Path, events: str) -> Path:
    text = (ROOT / "examples" / "surveillance" / "spec.yaml").read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("events:")]
    folder.mkdir(parents=True, exist_ok=True)
    spec = folder / "spec.yaml"
    spec.write_text("\n".join(lines) + f"\nevents: {events}\n", encoding="utf-8")
    return spec


@pytest.fixture()
def secret(tmp_path: Path) -> Path:
    p = tmp_path / "shadow"
    p.write_text(f"{SECRET}\nsecret: two\n", encoding="utf-8")
    return p


def _check(spec: Path, *flags: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(EXE), "check", str(spec), *flags], capture_output=True,
                          text=True, timeout=120, cwd=spec.parent)


def test_an_events_path_outside_the_spec_folder_is_refused_unread(tmp_path: Path,
                                                                   secret: Path) -> None:
    spec = _spec(tmp_path / "lab", "../shadow")
    got = _check(spec)
    assert got.returncode == 1
    assert "outside the spec's folder" in got.stdout and "events" in got.stdout
    assert SECRET not in got.stdout + got.stderr and "secret" not in got.stdout.lower()


def test_an_absolute_path_and_a_symlink_out_are_refused(tmp_path: Path, secret: Path) -> None:
    spec = _spec(tmp_path / "lab", str(secret))
    r = check_file(spec)
    assert not r.valid and "outside the spec's folder" in str(r.errors[0])
    (tmp_path / "lab" / "events.yaml").symlink_to(secret)
    spec = _spec(tmp_path / "lab", "events.yaml")
    r = check_file(spec)
    assert not r.valid and "outside the spec's folder" in str(r.errors[0])


def test_allowed_outside_a_non_event_file_is_reported_without_its_content(
        tmp_path: Path, secret: Path) -> None:
    spec = _spec(tmp_path / "lab", "../shadow")
    got = _check(spec, "--allow-outside-paths")
    assert got.returncode == 1
    assert "is not an event file" in got.stdout
    assert SECRET not in got.stdout + got.stderr and "two" not in got.stdout
    r = check_file(spec, limits=Limits(allow_outside_paths=True))
    assert not r.valid and r.errors[0].location is not None


def test_event_files_below_the_spec_folder_still_load(tmp_path: Path) -> None:
    src = ROOT / "examples" / "surveillance" / "events.yaml"
    (tmp_path / "lab" / "scenarios").mkdir(parents=True)
    (tmp_path / "lab" / "scenarios" / "e.yaml").write_text(src.read_text(encoding="utf-8"),
                                                          encoding="utf-8")
    spec = _spec(tmp_path / "lab", "scenarios/e.yaml")
    assert check_file(spec, product=False).valid
