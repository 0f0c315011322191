"""``ltlreact check`` and ``ltlreact schema``: exit codes, text and JSON output."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from spec_helpers import BASE

from ltlreact.cli.main import main


def test_check_examples_valid(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["check", "examples/surveillance/spec.yaml", "examples/warehouse/spec.yaml"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "omega1 {phi1, phi3, phi4, phi5}" in out and "omega2 {phi2, phi6}" in out
    assert "omega3 {phi9, phi10}  robots {r3}" in out


def test_check_json_single_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "spec.yaml"
    p.write_text(BASE.replace("motion: 4}", "motion: 4, speed: 3}"), encoding="utf-8")
    rc = main(["check", "--json", str(p)])
    obj = json.loads(capsys.readouterr().out)
    assert rc == 1
    assert obj["valid"] is False and obj["groups"] == []
    (err,) = obj["errors"]
    assert err["file"] == str(p) and (err["line"], err["column"]) == (6, 34)
    assert err["path"] == "robots.r1.speed" and err["message"] == "unknown key 'speed'"
    assert set(err) >= {"file", "line", "column", "path", "message", "hint"}


def test_check_json_several_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(BASE, encoding="utf-8")
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspace: [", encoding="utf-8")
    rc = main(["check", "--json", "--no-product", str(good), str(bad)])
    obj = json.loads(capsys.readouterr().out)
    assert rc == 1 and obj["valid"] is False
    assert [f["valid"] for f in obj["files"]] == [True, False]
    assert obj["files"][0]["groups"] == [["q1", "q2"]]


def test_check_text_invalid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "spec.yaml"
    p.write_text(BASE.replace("start: [0, 0]", "start: [2, 2]"), encoding="utf-8")
    assert main(["check", str(p)]) == 1
    out = capsys.readouterr().out
    assert f"{p}:6:15: robots.r1.start: robot r1 starts on the obstacle (2, 2)" in out
    assert "hint:" in out


def test_check_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "missing.yaml")]) == 2
    assert main(["check", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


def test_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["additionalProperties"] is False
    assert {"workspace", "robots", "propositions", "sensors", "queries", "phi",
            "environment", "events"} <= set(schema["properties"])
