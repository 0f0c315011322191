"""Each verb's documented errors (docs/cli.md, docs/spec-format.md), as a user meets them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from acceptance.accept_lib import (
    DATA,
    SURVEILLANCE,
    cli,
    monitors_cli,
    no_traceback,
    omegas,
    one_json,
    show,
)

MISSING = "/nonexistent/acceptance/spec.yaml"


@pytest.fixture(scope="module")
def surveillance_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small run directory of the surveillance example (its trace and summary)."""
    out = tmp_path_factory.mktemp("errors") / "run"
    proc = cli("simulate", SURVEILLANCE, "--out", out, timeout=180)
    assert proc.returncode == 0 and (out / "trace.jsonl").is_file(), show(proc)
    return out


def _exit2_naming(proc, *names: str) -> None:
    assert proc.returncode == 2, "want exit 2 (usage or input error)" + show(proc)
    no_traceback(proc)
    for name in names:
        assert name in proc.stderr, f"the message does not name {name!r}" + show(proc)


# ------------------------------------------------------------------ missing spec file: exit 2

MISSING_SPEC = {
    "check": ["check", MISSING],
    "plan": ["plan", MISSING],
    "simulate": ["simulate", MISSING, "--out", "{tmp}/out"],
    "run": ["run", MISSING, "--out", "{tmp}/out"],
    "monitor": ["monitor", "{trace}", "--spec", MISSING],
    "fuzz": ["fuzz", MISSING, "--out", "{tmp}/out", "--examples", "2"],
    "report": ["report", "{run}", "--spec", MISSING, "--out", "{tmp}/out"],
}


@pytest.mark.parametrize("verb", sorted(MISSING_SPEC))
def test_missing_spec_file_exits_2(verb: str, tmp_path: Path, surveillance_run: Path) -> None:
    args = [a.format(tmp=tmp_path, trace=surveillance_run / "trace.jsonl", run=surveillance_run)
            for a in MISSING_SPEC[verb]]
    proc = cli(*args, cwd=tmp_path)
    _exit2_naming(proc, MISSING)
    written = [p for p in (tmp_path / "out").rglob("*") if p.is_file()]
    assert not written, f"wrote {written} for a missing spec"


def test_monitor_missing_trace_exits_2(tmp_path: Path) -> None:
    trace = tmp_path / "no-such-trace.jsonl"
    for proc in (cli("monitor", trace, "--spec", SURVEILLANCE),
                 monitors_cli(trace, "--spec", SURVEILLANCE)):
        _exit2_naming(proc, str(trace))


def test_report_missing_run_directory_exits_2(tmp_path: Path) -> None:
    missing = tmp_path / "no-such-run"
    _exit2_naming(cli("report", missing, "--out", tmp_path / "rep"), str(missing))


# ------------------------------------------------------ unknown flag: exit 2, "did you mean"

NEAR_MISS = {
    "check": (["check", str(SURVEILLANCE), "--jsno"], "--json"),
    "plan": (["plan", str(SURVEILLANCE), "--sensrs", "b1=0"], "--sensors"),
    "simulate": (["simulate", str(SURVEILLANCE), "--out", "{tmp}/o", "--polcy", "wait"],
                 "--policy"),
    "run": (["run", str(SURVEILLANCE), "--out", "{tmp}/o", "--polcy", "wait"], "--policy"),
    "monitor": (["monitor", "{trace}", "--spec", str(SURVEILLANCE), "--jsno"], "--json"),
    "fuzz": (["fuzz", str(SURVEILLANCE), "--out", "{tmp}/o", "--exampels", "2"], "--examples"),
    "report": (["report", "{run}", "--out", "{tmp}/o", "--formts", "md"], "--formats"),
    "bench": (["bench", "--lst"], "--list"),
}


@pytest.mark.parametrize("verb", sorted(NEAR_MISS))
def test_unknown_flag_exits_2_with_did_you_mean(verb: str, tmp_path: Path,
                                                surveillance_run: Path) -> None:
    argv, right = NEAR_MISS[verb]
    args = [a.format(tmp=tmp_path, trace=surveillance_run / "trace.jsonl", run=surveillance_run)
            for a in argv]
    proc = cli(*args, cwd=tmp_path)
    wrong = next(a for a in args if a.startswith("--") and a not in ("--out", "--spec"))
    _exit2_naming(proc, wrong)
    assert "did you mean" in proc.stderr and right in proc.stderr, \
        f"no 'did you mean {right}' hint for {wrong}" + show(proc)
    assert not (tmp_path / "o").exists(), "a bad flag still wrote output"


def test_python_m_monitors_unknown_flag_did_you_mean(surveillance_run: Path) -> None:
    proc = monitors_cli(surveillance_run / "trace.jsonl", "--spec", SURVEILLANCE, "--jsno")
    _exit2_naming(proc, "--jsno")
    assert "did you mean" in proc.stderr and "--json" in proc.stderr, show(proc)


# ------------------------------------------------------------ plan: bad sensors and locations


def test_plan_location_outside_the_grid_exits_2() -> None:
    proc = cli("plan", SURVEILLANCE, "--locations", "intrusion=50,50")
    _exit2_naming(proc, "intrusion", "50")


def test_plan_location_of_a_sensor_without_one_exits_2() -> None:
    proc = cli("plan", SURVEILLANCE, "--locations", "b1=1,1")
    _exit2_naming(proc, "b1")
    assert "intrusion" in proc.stderr, "the hint does not list the located sensors" + show(proc)


def test_plan_unknown_sensor_did_you_mean() -> None:
    proc = cli("plan", SURVEILLANCE, "--sensors", "intrusoin=1")
    _exit2_naming(proc, "intrusoin")
    assert "did you mean intrusion" in proc.stderr, show(proc)


def test_plan_bad_sensor_value_exits_2() -> None:
    _exit2_naming(cli("plan", SURVEILLANCE, "--sensors", "b1=maybe"), "b1")


# ------------------------------------------------------------------------------- check


def test_check_without_file_checks_the_bundled_example(elsewhere: Path) -> None:
    proc = cli("check", cwd=elsewhere)
    assert proc.returncode == 0, show(proc)
    no_traceback(proc)
    assert "surveillance" in proc.stdout and "valid" in proc.stdout, show(proc)
    assert "omega1 {phi1, phi3, phi4, phi5}" in proc.stdout, show(proc)
    js = cli("check", "--json", cwd=elsewhere)
    assert js.returncode == 0, show(js)
    doc = one_json(js)
    assert Path(doc["file"]).resolve() == SURVEILLANCE.resolve(), show(js)
    assert doc["group_names"] == omegas(2), show(js)


def test_check_invalid_spec_exits_1_with_a_located_hint() -> None:
    spec = DATA / "invalid.yaml"
    proc = cli("check", spec)
    assert proc.returncode == 1, show(proc)
    no_traceback(proc)
    assert f"{spec}:7:" in proc.stdout + proc.stderr, "no FILE:LINE location" + show(proc)
    assert "did you mean 'motion'" in proc.stdout + proc.stderr, show(proc)
    js = cli("check", spec, "--json")
    assert js.returncode == 1, show(js)
    doc = one_json(js)
    assert doc["valid"] is False and doc["errors"], show(js)
    assert doc["errors"][0]["path"] == "robots.r1.motoin" and doc["errors"][0]["line"] == 7


def test_check_shared_start_cell_names_both_robots() -> None:
    spec = DATA / "shared-start.yaml"
    proc = cli("check", spec)
    assert proc.returncode == 1, show(proc)
    no_traceback(proc)
    text = proc.stdout + proc.stderr
    assert "alpha" in text and "beta" in text and "[1, 1]" in text, show(proc)
    assert "drone" not in text.split("hint")[0], "the UAV of another layer may share the cell"
    doc = one_json(cli("check", spec, "--json"))
    assert [e["path"] for e in doc["errors"]] == ["robots.beta.start"], doc


def test_check_several_files_one_invalid_exits_1() -> None:
    proc = cli("check", SURVEILLANCE, DATA / "invalid.yaml", "--json")
    assert proc.returncode == 1, show(proc)
    doc = one_json(proc)
    assert doc["valid"] is False and [f["valid"] for f in doc["files"]] == [True, False]


# ----------------------------------------------------------- violated and inconclusive runs


def test_run_violated_exits_1(tmp_path: Path) -> None:
    proc = cli("run", DATA / "meet.yaml", "--out", tmp_path / "run", cwd=tmp_path,
               timeout=180)
    assert proc.returncode == 1, show(proc)
    no_traceback(proc)
    assert "Phi VIOLATED" in proc.stdout and "meet: violated" in proc.stdout, show(proc)
    assert json.loads((tmp_path / "run" / "monitor.json").read_text())["verdict"] == "violated"


def test_run_with_a_short_horizon_is_inconclusive_exit_3(tmp_path: Path) -> None:
    proc = cli("run", SURVEILLANCE, "--steps", "5", "--max-steps", "5", "--out", tmp_path / "run",
               cwd=tmp_path,
               timeout=180)
    assert proc.returncode == 3, show(proc)
    no_traceback(proc)
    assert "Phi INCONCLUSIVE" in proc.stdout, show(proc)


def test_monitor_trace_without_lasso_is_inconclusive_exit_3(tmp_path: Path,
                                                             surveillance_run: Path) -> None:
    lines = (surveillance_run / "trace.jsonl").read_text().splitlines()
    kept = [ln for ln in lines if json.loads(ln).get("type") not in ("lasso", "lasso-product")]
    assert len(kept) == len(lines) - 1, "the surveillance run has no lasso record"
    trace = tmp_path / "finite.jsonl"
    trace.write_text("\n".join(kept) + "\n")
    for proc in (cli("monitor", trace, "--spec", SURVEILLANCE),
                 monitors_cli(trace, "--spec", SURVEILLANCE)):
        assert proc.returncode == 3, show(proc)
        no_traceback(proc)
        assert "Phi: INCONCLUSIVE" in proc.stdout, show(proc)


def test_monitor_malformed_trace_exits_2_naming_the_line(tmp_path: Path,
                                                         surveillance_run: Path) -> None:
    lines = (surveillance_run / "trace.jsonl").read_text().splitlines()
    lines[3] = lines[3][: len(lines[3]) // 2]  # a truncated JSON record on line 4
    trace = tmp_path / "broken.jsonl"
    trace.write_text("\n".join(lines) + "\n")
    proc = cli("monitor", trace, "--spec", SURVEILLANCE)
    _exit2_naming(proc, str(trace))
    assert ":4" in proc.stderr or "line 4" in proc.stderr, "the message names no line" + show(proc)


def test_check_unsatisfiable_phi_exits_1() -> None:
    spec = DATA / "unsat.yaml"
    proc = cli("check", spec)
    assert proc.returncode == 1, show(proc)
    no_traceback(proc)
    assert "unsatisfiable" in proc.stdout + proc.stderr and "queries[0].then" in proc.stdout, \
        show(proc)


def test_run_without_spec_from_another_directory(elsewhere: Path) -> None:
    """``run`` with no SPEC runs the bundled surveillance example into ./runs/."""
    proc = cli("run", cwd=elsewhere, timeout=180)
    assert proc.returncode == 0, show(proc)
    no_traceback(proc)
    assert "Phi SATISFIED" in proc.stdout, show(proc)
    runs = sorted((elsewhere / "runs").glob("surveillance-*"))
    assert len(runs) == 1 and (runs[0] / "summary.json").is_file(), show(proc)
    assert Path(json.loads((runs[0] / "summary.json").read_text())["spec"]).resolve() \
        == SURVEILLANCE.resolve()
