"""The surveillance example's event files, run by the installed ``ltlreact``.

``examples/surveillance/events.yaml`` (what ``ltlreact run`` simulates) honours
the spec's environment model: the run logs no assumption break under either
policy, and the intruder is lost through the model's own response.
``examples/surveillance/events-paper.yaml`` is the paper's literal trace, whose
step-72 reset is the one assumption break.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SURV = ROOT / "examples" / "surveillance"
LTLREACT = Path(sys.executable).parent / "ltlreact"


def _simulate(events: Path, out: Path, policy: str) -> dict:
    if not LTLREACT.is_file():
        pytest.skip(f"{LTLREACT} is not installed")
    proc = subprocess.run([str(LTLREACT), "simulate", "examples/surveillance/spec.yaml",
                           "--events", str(events.relative_to(ROOT)), "--out", str(out),
                           "--policy", policy], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "summary.json").read_text())


def _records(out: Path) -> list[dict]:
    return [json.loads(ln) for ln in (out / "events.jsonl").read_text().splitlines()
            if ln.strip()]


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_bundled_surveillance_events_break_no_assumption(policy: str, tmp_path: Path) -> None:
    out = tmp_path / policy
    summary = _simulate(SURV / "events.yaml", out, policy)
    assert summary["policy"] == policy and summary["lasso"] is True
    assert "assumption-broken" not in summary["event_kinds"], summary["event_kinds"]
    records = _records(out)
    assert not [r for r in records if r["type"] == "assumption-broken"]
    # the intruder is lost through the model's response (a UGV next to it), not an event
    done = [r for r in records if r["type"] == "response-complete"]
    assert {r["sensor"] for r in done} == {"intrusion", "b3"}
    events = [r for r in records if r["type"] == "event"]
    assert not [e for e in events if e.get("set", {}).get("intrusion") is False]
    assert summary["response_steps"]["intrusion"]


def test_bundled_spec_names_the_clean_events() -> None:
    from ltlreact.spec import load_spec

    spec = load_spec(SURV / "spec.yaml")
    assert spec.events_path == SURV / "events.yaml"


def test_the_papers_trace_is_kept_and_breaks_the_assumption_once(tmp_path: Path) -> None:
    out = tmp_path / "paper"
    summary = _simulate(SURV / "events-paper.yaml", out, "wait")
    assert summary["event_kinds"].get("assumption-broken") == 1
    broken = [r for r in _records(out) if r["type"] == "assumption-broken"]
    assert [(b["step"], b["sensor"]) for b in broken] == [(72, "intrusion")]
