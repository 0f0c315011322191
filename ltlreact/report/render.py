"""Assemble a report from run, fuzz and benchmark inputs; write Markdown, HTML, LaTeX, figures.

A report is built once as a list of blocks (headings, paragraphs, tables,
figures, code: :mod:`ltlreact.report.blocks`) and rendered from the same
blocks to Markdown (figures as files beside it) and to one self-contained
HTML page (figures embedded as base64 PNG), so the two never disagree.
``tex`` writes the tables as booktabs LaTeX and a ``report.tex`` fragment
including the vector figures. Layout of the output directory
(docs/report.md)::

    OUT/report.md  OUT/report.html  OUT/report.json  OUT/report.tex
    OUT/figures/<run>-timeline.{png,svg,pdf}   OUT/figures/<run>-epochs.{...}
    OUT/tables/<run>-queries.tex  OUT/tables/table3.tex
    OUT/inputs/<run>-events.yaml   (the run's events, to regenerate the run)

Why one module of over 600 lines: ``_Builder`` is the one place that decides
what a report holds, section by section (run, fuzz campaign, benchmarks);
what it draws and how it renders live in figures, bench_figures and blocks.
"""

from __future__ import annotations

import json
import math
import platform
import re
import shlex
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from ltlreact.errors import ReportInputError
from ltlreact.fileio import check_output_dir, write_atomic, write_bytes_atomic
from ltlreact.report import blocks as blk
from ltlreact.report import escape as esc
from ltlreact.report import figures as figs
from ltlreact.report import metrics as met
from ltlreact.report import tables as tab
from ltlreact.report.data import (
    BenchData,
    FuzzData,
    RunData,
    classify,
    load_bench,
    load_fuzz,
    load_run,
    read_json,
)

__all__ = ["DEFAULT_FORMATS", "FORMATS", "ReportResult", "build_report", "versions"]

#: Every output format ``--formats`` accepts.
FORMATS = ("md", "html", "tex", "pdf", "png", "svg")
#: What ``ltlreact report`` writes without ``--formats``.
DEFAULT_FORMATS = ("md", "html", "tex", "pdf", "png", "svg")
_PACKAGES = ("ltlreact", "matplotlib", "numpy", "networkx", "PyYAML", "hypothesis")


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote."""

    out: Path
    files: tuple[Path, ...]
    data: Mapping[str, Any] = field(repr=False)

    def file(self, name: str) -> Path:
        """Return the written file called ``name`` (relative to ``out``), or raise."""
        p = self.out / name
        if p not in self.files:
            raise ReportInputError(f"{name} was not written",
                                   hint="ask for its format with --formats")
        return p


def versions() -> dict[str, str | None]:
    """Return Python, Spot and package versions and the platform."""
    from ltlreact.logic.spot_adapter import spot_version

    out: dict[str, str | None] = {"python": platform.python_version(), "spot": spot_version(),
                                  "platform": platform.platform()}
    for p in _PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = None
    return out


def _label(path: Path, taken: set[str]) -> str:
    base = re.sub(r"[^A-Za-z0-9_.-]+", "-", path.resolve().name).strip("-") or "run"
    label, k = base, 2
    while label in taken:
        label, k = f"{base}-{k}", k + 1
    taken.add(label)
    return label


def _fmt(v: Any, digits: int = 0) -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and not v.is_integer() or digits:
        return f"{float(v):.{digits or 1}f}"
    return str(int(v)) if isinstance(v, float) else str(v)


def _mmm(d: Mapping[str, Any], digits: int = 0) -> str:
    if not d or d.get("min") is None:
        return "-"
    return " / ".join(_fmt(d[k], digits) for k in ("min", "median", "max"))


def _ms(d: Mapping[str, Any]) -> str:
    if not d or d.get("mean") is None:
        return "-"
    return f"{1000 * d['mean']:.1f} / {1000 * d['max']:.1f}"


class _Builder:
    def __init__(self, out: Path, formats: Sequence[str], route: str,
                 figure_width: str = "page",
                 window: tuple[int, int | None] | None = None) -> None:
        self.out = out
        self.formats = tuple(formats)
        self.route = route
        self.width = figure_width
        self.window = window
        self.blocks: list[blk.Block] = []
        self.files: list[Path] = []
        self.data: dict[str, Any] = {"runs": {}, "fuzz": [], "benchmarks": [], "table3": [],
                                     "warnings": []}
        self.tex: list[str] = []
        self.commands: list[str] = []

    # -- output helpers ---------------------------------------------------------------------
    def write(self, rel: str, text: str | bytes) -> Path:
        p = self.out / rel
        if isinstance(text, bytes):
            write_bytes_atomic(p, text)
        else:
            write_atomic(p, text)
        self.files.append(p)
        return p

    def figure(self, fig: Any, stem: str, caption: str) -> None:
        """Write ``fig`` in the asked formats, add its block and its LaTeX snippet.

        The LaTeX snippet ``figures/<stem>.tex`` includes the figure at its
        natural size (made at one column or the page width, so its fonts
        print at the size they were drawn): ``figure`` for one column,
        ``figure*`` for the page width.
        """
        png = figs.png_bytes(fig) if "png" in self.formats or "html" in self.formats else b""
        if "png" in self.formats:
            self.write(f"figures/{stem}.png", png)
        vector = [f for f in ("svg", "pdf") if f in self.formats]
        self.files.extend(figs.save(fig, self.out / "figures" / stem, vector).values())
        self.blocks.append(blk.Figure(stem=stem, caption=caption, png=png))
        self.data.setdefault("figures", {})[stem] = {
            "caption": caption, "width_in": round(float(fig.get_figwidth()), 3),
            "height_in": round(float(fig.get_figheight()), 3)}
        if "tex" in self.formats:
            ext = "pdf" if "pdf" in self.formats else "png" if "png" in self.formats else None
            if ext:
                env = "figure*" if fig.get_figwidth() > 4 else "figure"
                self.write(f"figures/{stem}.tex",
                           f"\\begin{{{env}}}[!htbp]\n\\centering\n"
                           f"\\includegraphics{{figures/{stem}.{ext}}}\n"
                           f"\\caption{{{tab.latex_escape(caption)}}}\n"
                           f"\\label{{fig:{stem}}}\n\\end{{{env}}}\n")
                self.tex.append(f"\\input{{figures/{stem}.tex}}\n")

    def table(self, header: Sequence[str], rows: Sequence[Sequence[str]], caption: str,
              tex_name: str | None = None) -> None:
        t = blk.Table(tuple(header), tuple(tuple(str(c) for c in r) for r in rows), caption)
        self.blocks.append(t)
        if tex_name and "tex" in self.formats:
            body = tab.latex_table(t.header, t.rows, caption=caption,
                                   label=f"tab:{tex_name}")
            self.write(f"tables/{tex_name}.tex", body)
            self.tex.append(f"\\input{{tables/{tex_name}.tex}}\n")

    def warn(self, label: str, run: RunData) -> None:
        for w in run.warnings:
            self.p(f"**Warning**: {esc.markdown(w)}.")
            self.data["warnings"].append(f"{label}: {w}")

    def h(self, level: int, text: str) -> None:
        self.blocks.append(blk.Heading(level, text))
        if level == 2:      # sections only: the floats carry the content in LaTeX
            self.tex.append(f"\\section*{{{tab.latex_escape(text)}}}\n")

    def p(self, text: str) -> None:
        self.blocks.append(blk.Para(text))

    # -- sections ---------------------------------------------------------------------------
    def overview(self, runs: Sequence[tuple[str, RunData, Mapping[str, Any]]]) -> None:
        rows = []
        for label, run, mon in runs:
            qs = mon.get("queries", {})
            ok = sum(1 for q in qs.values() if q.get("verdict") == "satisfied")
            rows.append((label, str(run.summary.get("spec")),
                         str(mon.get("verdict", "unknown")).upper(),
                         f"{ok} of {len(qs)} satisfied", str(len(run.steps)),
                         f"{len(run.parts)} parts" if run.parts is not None
                         else "-" if run.loop_start is None else str(run.loop_start)
                         + (" (product)" if run.periods is not None else ""),
                         "ok" if not mon.get("safety") else f"{len(mon['safety'])} finding(s)"))
        self.table(("run", "spec", "Phi (monitor)", "queries", "steps", "loop from",
                    "safety"), rows, "Overview: the independent monitor's verdict per run")

    def run_section(self, run: RunData, label: str, monitor: Mapping[str, Any]) -> None:
        rows = met.query_rows(run, monitor)
        self.h(2, f"Run {label}: {run.name}")
        self._run_intro(run, label, rows, monitor)
        groups = met.groups_of(run)
        self._group_tables(run, label, groups)
        self._query_tables(label, rows, monitor.get("safety", []))
        resp = self._sensor_tables(run, label)
        eps = self._run_figures(run, label)
        self.data["runs"][label] = _run_data(run, monitor, rows, resp, eps, groups)
        self._events_file(run, label)

    def _run_intro(self, run: RunData, label: str, rows: Sequence[met.QueryRow],
                   monitor: Mapping[str, Any]) -> None:
        """Say what the monitor found and how the run went."""
        s = run.summary
        verdicts = esc.markdown(", ".join(f"{q.name} {q.verdict}" for q in rows))
        safety = monitor.get("safety", [])
        self.p(f"**Spec** {esc.markdown_code(s.get('spec'))} (SHA-256 "
               f"{esc.markdown_code(str(s.get('spec_sha256'))[:16] + '…')}). "
               f"**Independent monitor**: Phi is "
               f"**{esc.markdown(str(monitor.get('verdict')).upper())}** "
               f"(routes: {esc.markdown(', '.join(monitor.get('routes', [])) or 'none')}"
               f"{_route_bounds_text(monitor)}); "
               "per query: "
               f"{verdicts}. Robot safety: "
               + ("ok (motion, collisions)." if not safety
                  else f"{len(safety)} violation(s), listed below.")
               + (" Environment: the events break its assumption "
                  f"{len(monitor['environment'])} time(s) (not a robot fault)."
                  if monitor.get("environment") else " Environment: within its model."))
        self.warn(label, run)
        ev = [e for e in run.events if e.get("type") == "event"]
        self.p(f"**Run**: {len(run.steps)} steps, {esc.markdown(run.lasso_text())}; policy "
               f"{esc.markdown_code(s.get('policy'))}, planner "
               f"engine {esc.markdown_code(s.get('engine'))}, seed {esc.markdown(s.get('seed'))}, "
               "plan latency "
               f"{s.get('plan_latency')} step(s); {len(ev)} sensor event(s) (last at step "
               f"{s.get('last_event_step')}); {s.get('plans')} plan(s) "
               f"({s.get('plans_failed')} failed, {s.get('plans_cached')} from the cache), "
               f"planning time {float(s.get('planning_s', {}).get('total', 0.0)):.3f} s in total."
               " Time is in simulation steps.")

    def _group_tables(self, run: RunData, label: str, groups: Sequence[met.GroupInfo]) -> None:
        """Tabulate the groups and, for a product lasso, each robot's period."""
        self.table(("group", "queries", "robots"),
                   [(g.name, ", ".join(g.queries), ", ".join(g.robots)) for g in groups],
                   f"Groups of {label} (the paper's creategroup, numbered in the order "
                   "`ltlreact check` lists them)")
        if run.parts is not None:
            self.table(("part", "robots", "sensors", "loop from step", "period"),
                       [(str(k + 1), ", ".join(p["robots"]), ", ".join(p["sensors"]) or "-",
                         str(p["loop_start"]), str(p["period"]))
                        for k, p in enumerate(run.parts)],
                       f"Parts of {label}: the run closed on its parts' own lassos (each "
                       "part's robots and sensors repeat their own loop; the monitor "
                       "decides each query on its part's lasso, docs/theory.md, \"Part "
                       "lassos\")")
            return
        if run.periods is None:
            return
        periods = run.periods
        group_of = {r: g.name for g in groups for r in g.robots}
        self.table(("robot", "group", f"period from step {run.loop_start}"),
                   [(r, group_of.get(r, "-"), str(p)) for r, p in periods.items()],
                   f"Product lasso of {label}: from step {run.loop_start} on each robot "
                   "repeats its own cycle of that many steps, and the sensors stay; the "
                   f"whole state repeats only every {math.lcm(1, *periods.values()):,} "
                   "steps (the monitor decides each query on the lcm of its robots' "
                   "periods)")

    def _query_tables(self, label: str, rows: Sequence[met.QueryRow],
                      safety: Sequence[Mapping[str, Any]]) -> None:
        """Tabulate the per-query results and the safety monitor's findings."""
        header = ("query", "group", "ψ (when)", "φ (then)", "activations", "verdict",
                  "monitor response min/med/max", "plan RT min/med/max", "re-plans",
                  "PT per re-plan mean/max (ms)")
        cells = [(q.name, q.group, q.psi, q.phi, str(q.activations), q.verdict,
                  _mmm(q.monitor_response), _mmm(q.plan_response)
                  + (f" ({q.unanswered} unanswered)" if q.unanswered else ""),
                  str(q.replans), _ms(q.planning_s)) for q in rows]
        self.h(3, "Queries")
        self.table(header, cells, f"Per-query results of {label} (steps; planning time in ms)",
                   tex_name=f"{label}-queries")
        self.p("*monitor response*: steps from an activation until `φ W ¬ψ` holds (the "
               "independent monitor); *plan RT*: steps from an activation until a plan serving "
               "the query is dispatched (the paper's RT, including the wait for the running "
               "suffix loop); *PT per re-plan*: planner wall time of the non-cached plans that "
               "served the query.")
        if safety:
            self.table(("step", "kind", "message"),
                       [(str(v.get("step")), str(v.get("kind")), str(v.get("message")))
                        for v in safety[:20]],
                       f"Safety monitor findings of {label}"
                       + (f" (first 20 of {len(safety)})" if len(safety) > 20 else ""))

    def _sensor_tables(self, run: RunData, label: str) -> list[dict[str, Any]]:
        """Tabulate the sensor changes and the environment's responses; return the changes."""
        resp = met.event_responses(run, responses=True)
        if resp:
            self.h(3, "Sensor events")
            self.table(("step", "set", "by", "groups re-planned", "RT (steps)"),
                       [(str(e["step"]), ", ".join(f"{k}={'T' if v else 'F'}"
                                                   for k, v in e["set"].items()),
                         "event" if e["by"] == "event" else "response complete",
                         ", ".join(e["groups"]) or "none", _fmt(e["rt"])) for e in resp],
                       f"Sensor changes of {label}: the events, and the sensors the "
                       "environment model set back to normal when the robots' response was "
                       "complete, with the plan response time (RT) to each")
        envr = run.summary.get("response_steps", {}) or {}
        if envr:
            self.table(("sensor", "responses completed", "steps min/med/max"),
                       [(k, str(len(v)), _mmm(met.stats(list(v)))) for k, v in envr.items()],
                       f"Environment responses of {label}: steps from a sensor change to the "
                       "completion of its response (the environment model)")
        return resp

    def _run_figures(self, run: RunData, label: str) -> list[met.Epoch]:
        """Draw the timeline and the plan epochs, tabulate the plans; return the epochs."""
        self.h(3, "Timeline")
        self.figure(figs.timeline(run, width=self.width, window=self.window),
                    f"{label}-timeline",
                    f"Timeline of {label} (like Fig. 3 of the paper): shaded sensor states, "
                    "planner invocations per group (bar: computing, ▼: dispatched) and what "
                    "each robot executes." + _window_note(run, self.window))
        eps = met.epochs(run)
        self.h(3, "Plans")
        more = (f" Only the first {figs.MAX_PANELS} of {len(eps)} epochs are drawn."
                if len(eps) > figs.MAX_PANELS else "")
        self.figure(figs.trajectories(run, width=self.width), f"{label}-epochs",
                    f"Plans of {label} at each plan epoch (like Figs. 4 and 5): prefix dashed, "
                    f"suffix loop solid, robots where the plan was dispatched.{more}")
        self.table(("epoch", "step", "group", "active queries", "Φ_redc", "cost prefix+suffix",
                    "planning (ms)"),
                   [(chr(97 + k) if k < 26 else str(k), str(ep.step), g,
                     ", ".join(ep.plans[g].get("active", ())) or "idle",
                     str(ep.plans[g].get("phi_redc", "")),
                     f"{ep.plans[g].get('cost_prefix', '-')}+{ep.plans[g].get('cost_suffix', '-')}",
                     f"{1000 * float(ep.plans[g].get('planning_s', 0.0)):.1f}"
                     + (" (cached)" if ep.plans[g].get("cached") else ""))
                    for k, ep in enumerate(eps) for g in ep.changed],
                   f"The plans of {label}, one line per re-planned group and epoch")
        return list(eps)

    def _events_file(self, run: RunData, label: str) -> None:
        evs = []
        for e in run.events:
            if e.get("type") != "event":
                continue
            rec: dict[str, Any] = {"step": int(e["step"])}
            if e.get("set"):
                rec["set"] = dict(e["set"])
            if e.get("location"):
                rec["location"] = {k: list(v) if isinstance(v, tuple | list) else v
                                   for k, v in e["location"].items()}
            evs.append(rec)
        rel = f"inputs/{label}-events.yaml"
        self.write(rel, "# the sensor events of the run, as an event file "
                        "(docs/spec-format.md)\n"
                   + yaml.safe_dump({"events": evs}, sort_keys=False, default_flow_style=None))
        s = run.summary
        spec = run.spec_path or s.get("spec")
        self.commands.append(
            f"ltlreact simulate {shlex.quote(str(spec))} --events "
            f"{shlex.quote(str(self.out / rel))} --policy {s.get('policy')} --seed "
            f"{s.get('seed')} --steps {s.get('steps_limit')} --engine {s.get('engine')} "
            f"--latency {s.get('plan_latency')} --workers 0 --out {shlex.quote(str(run.path))}")

    def fuzz_section(self, fz: FuzzData, taken: set[str]) -> None:
        self.h(2, f"Fuzz campaign {fz.path.name}")
        flat = tab._flat({k: v for k, v in fz.summary.items() if k != "counterexample"})
        scalars = [(k, v if isinstance(v, str) else json.dumps(met._thaw(v)))
                   for k, v in flat.items()
                   if not isinstance(v, Mapping | tuple) or len(json.dumps(met._thaw(v))) < 120]
        self.table(("field", "value"), scalars, f"Summary of the fuzz campaign {fz.path.name}")
        self._campaign_outcomes(fz)
        cex_info = fz.summary.get("counterexample")
        if isinstance(cex_info, Mapping):
            for why in cex_info.get("failures", ())[:10]:
                self.p(f"Counterexample failure: {esc.markdown(why)}")
            cfg = fz.summary.get("config", {})
            if (fz.path / "counterexample.yaml").is_file() and isinstance(cfg, Mapping):
                self.commands.append(
                    f"ltlreact simulate {shlex.quote(str(cfg.get('spec')))} --events "
                    f"{shlex.quote(str(fz.path / 'counterexample.yaml'))} --policy "
                    f"{cfg.get('policy')} --steps {cfg.get('steps')} --out "
                    f"{shlex.quote(str(fz.path / 'counterexample'))}")
        if not fz.counterexamples:
            self.p("No counterexample run directory was found in the campaign.")
        for cex in fz.counterexamples:
            run = load_run(cex)
            label = _label(cex, taken)
            self.warn(label, run)
            self.p(f"Counterexample {esc.markdown_code(cex)}: {len(run.steps)} steps"
                   + (f", {'product ' if run.periods is not None else ''}lasso from step "
                      f"{run.loop_start}" if run.loop_start is not None else "")
                   + (f", {run.lasso_text()}" if run.parts is not None else "") + ".")
            monitor = met.monitor_result(run, self.route)
            bad = [f"{k} {v.get('verdict')}" for k, v in monitor.get("queries", {}).items()
                   if v.get("verdict") != "satisfied"]
            self.p(f"Monitor: Phi {esc.markdown(str(monitor.get('verdict')).upper())}"
                   + (f"; {esc.markdown(', '.join(bad))}" if bad else "")
                   + (f"; {len(monitor.get('safety', []))} safety finding(s)"
                      if monitor.get("safety") else "") + ".")
            self.figure(figs.timeline(run, width=self.width, window=self.window),
                        f"{label}-timeline",
                        f"Timeline of the counterexample {label} (the shrunk schedule)."
                        + _window_note(run, self.window))
            self.figure(figs.trajectories(run, width=self.width), f"{label}-epochs",
                        f"Plans of the counterexample {label} at each plan epoch.")
        self.data["fuzz"].append({"dir": str(fz.path), "summary": met._thaw(fz.summary),
                                  "counterexamples": [str(c) for c in fz.counterexamples]})

    def _campaign_outcomes(self, fz: FuzzData) -> None:
        """Tabulate a campaign directory's examples per outcome and every counterexample.

        Read from ``results/*.json`` (one record per finished example,
        docs/fuzzing.md) and ``manifest.json``'s runs; each failing example
        is listed with the monitor's explanation and its event file.
        """
        recs = []
        for f in sorted((fz.path / "results").glob("*.json")):
            try:
                rec = json.loads(f.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if isinstance(rec, dict):
                recs.append(rec)
        if not recs:
            return
        counts: dict[tuple[str, str], int] = {}
        for r in recs:
            key = (str(r.get("phase", "generate")), str(r.get("verdict")))
            counts[key] = counts.get(key, 0) + 1
        manifest = fz.path / "manifest.json"
        runs = (read_json(manifest).get("runs") or []) if manifest.is_file() else []
        self.table(("phase", "outcome", "examples"),
                   [(ph, v, str(n)) for (ph, v), n in sorted(counts.items())],
                   f"Outcomes of the campaign {fz.path.name}: {len(recs)} finished examples "
                   f"in {len(runs) or '?'} run(s) (results/*.json; shrink: runs of the "
                   "shrinker on a failing example)",
                   tex_name=f"{_slug(fz.path.name)}-outcomes")
        self.data.setdefault("campaigns", {})[str(fz.path)] = {
            f"{ph}:{v}": n for (ph, v), n in counts.items()}
        bad = [r for r in recs if r.get("failures")]
        if bad:
            self.table(("example", "events", "steps", "verdict", "explanation (monitor)",
                        "event file"),
                       [(Path(str(r.get("file", "?"))).stem, str(r.get("events")),
                         str(r.get("steps")), str(r.get("verdict")),
                         "; ".join(str(x) for x in r.get("failures", ()))[:300],
                         str(r.get("cex_file", "-"))) for r in bad[:50]],
                       f"Counterexamples of {fz.path.name}"
                       + (f" (first 50 of {len(bad)})" if len(bad) > 50 else "")
                       + ": every failing example, the monitor's explanation, and the event "
                         "file that `ltlreact simulate SPEC --events FILE` replays (a "
                         "timeline each is drawn below for those with a run directory)",
                       tex_name=f"{_slug(fz.path.name)}-counterexamples")

    def bench_section(self, benches: Sequence[BenchData], runs: Sequence[RunData]) -> None:
        """Write Table III (ours, the paper's) and every benchmark's tables and figures."""
        self.h(2, "Scalability (Table III)")
        ours = tab.table3_rows(runs)
        if ours:
            self.table(tab.TABLE3_HEADER, [r.cells() for r in ours],
                       "Table III from our runs: mean ± sd over the runs of each spec "
                       "(PT: total planning time per run in s; RT: mean steps from a sensor "
                       "event to its plan)", tex_name="table3")
            self.data["table3"] = [r.cells() for r in ours]
        self.table(("WS", "#R", "#K", "#AP", "#Events", "PT (s)", "RT (s)"), tab.paper_rows(),
                   "Table III as published (Singh & Saha; PT and RT in seconds, ROS/Gazebo "
                   "on a 3.4 GHz quad-core)", tex_name="table3-paper")
        self._scenario_table(benches)
        self._bench_results(benches)

    def _bench_results(self, benches: Sequence[BenchData]) -> None:
        """Write every benchmark's compact tables and the figures drawn from them."""
        from ltlreact.report import bench_figures as bf
        from ltlreact.report import bench_report as br

        named = br.by_name(benches)
        self.h(2, "Benchmarks")
        for b in benches:
            self.data["benchmarks"].append({"file": str(b.path), "benchmark": b.benchmark,
                                            "provenance": br.provenance(b)})
            for t in br.bench_tables(b):
                self.table(t.header, t.rows, t.caption, tex_name=t.name)
                if t.name == "table3-closed-loop":
                    self.data["table3_closed_loop"] = {"header": list(t.header),
                                                       "rows": [list(r) for r in t.rows]}

        def where(*names: str) -> str:
            return "; ".join(f"{n}.json: {br.provenance(named[n])}" for n in names
                             if n in named)

        w = self.width
        fig = bf.grid_figure(benches, width=w)
        if fig is not None:
            src, _ = br.mtstar_measured([b.path.parent for b in benches])
            self.figure(fig, "bench-grid-size",
                        "Planning time against grid size (log scales): ltlreact beside the "
                        "exact engine and the naive product on the baseline instance, and "
                        "beside MT* on MT*'s workspaces"
                        + (f" (MT* measured, {src.parent.name}/README.md)" if src else "")
                        + f". {where('baseline', 'plan_mtstar')}")
        fig = bf.robots_figure(benches, width=w)
        if fig is not None:
            self.figure(fig, "bench-robots",
                        "Planning time against the number of robots (log scale): ltlreact, "
                        "exact and naive on the baseline's smallest grid, ltlreact and MT* "
                        "on MT*'s 9 × 9 workspace, the Table III rows beside the paper's PT. "
                        + where("baseline", "plan_mtstar", "plan_scalability"))
        if "table3" in named:
            fig = bf.table3_figure(named["table3"], width=w)
            if fig is not None:
                self.figure(fig, "bench-table3",
                            "Table III per row: our PT and RT (wait and preempt policies) "
                            "beside the paper's, mean ± sd as error bars (log scale). "
                            + where("table3"))
        if "stretch" in named:
            fig = bf.replan_figure(named["stretch"], width=w)
            if fig is not None:
                self.figure(fig, "bench-stretch-replan",
                            "Re-plan times of the stretch rows (past the paper): the "
                            "planning time of every plan that answered an event. "
                            + where("stretch"))
        fig = bf.throughput_figure(benches, width=w)
        if fig is not None:
            self.figure(fig, "bench-throughput",
                        "Throughput of the independent monitor (trace steps per second, "
                        "reading and both routes) and of the fuzzer (examples per minute). "
                        + where("monitor_throughput", "fuzz_throughput"))

    def _scenario_table(self, benches: Sequence[BenchData]) -> None:
        """Table III layout for benchmark rows named after ltlreact.scenarios rows."""
        from ltlreact.scenarios import ROWS

        known = {r.name: r for r in ROWS}
        paper = {(w, rr): (pt, rt) for w, rr, _k, _ap, _e, pt, rt in tab.PAPER_TABLE_III}
        cells = []
        for b in benches:
            for rec in b.rows:
                sc = known.get(str(rec.get("row", "")))
                if sc is None:
                    continue
                ws = f"{sc.ws} × {sc.ws}"
                rr = sc.robots.replace("+", " + ")
                pt = next((rec[k] for k in ("pt_s", "total_cold_s_median", "total_s_median")
                           if isinstance(rec.get(k), int | float)), None)
                warm = rec.get("total_warm_s_median")
                cells.append([ws, rr, str(sc.sensors), str(sc.propositions),
                              "-" if pt is None else f"{float(pt):.3f}",
                              f"{float(warm):.3f}" if isinstance(warm, int | float) else "-",
                              paper.get((ws, rr), ("-", "-"))[0], b.path.name])
        if cells:
            self.table(("WS", "#R", "#K", "#AP", "PT ours cold (s)", "PT ours warm (s)",
                        "PT paper (s)", "source"), cells,
                       "Table III, planning time of the initial plans: ours (median wall time, "
                       "cold and warm planner cache) beside the paper's PT",
                       tex_name="table3-planning")
            self.data["table3_planning"] = cells

    def repro_section(self, runs: Sequence[RunData], command: str) -> None:
        self.h(2, "Reproducibility")
        v = versions()
        self.table(("component", "version"), [(k, str(val)) for k, val in v.items()],
                   "Versions used to make this report")
        if runs:
            self.table(("run", "spec", "SHA-256", "seed", "policy", "engine", "Python of the run"),
                       [(lab, str(r.summary.get("spec")), str(r.summary.get("spec_sha256")),
                         str(r.summary.get("seed")), str(r.summary.get("policy")),
                         str(r.summary.get("engine")), str(r.summary.get("python", "?")))
                        for lab, r in zip(self.data["runs"], runs, strict=True)],
                       "Inputs of each run (spec file hash, seed, policy, planner engine)")
        self.p("Regenerate the runs from the saved event files, then every figure and table "
               "of this report:")
        self.blocks.append(blk.Code("\n".join([*self.commands, command])))
        self.data["versions"] = v
        self.data["commands"] = [*self.commands, command]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "-", text).strip("-") or "campaign"


def _window_note(run: RunData, window: tuple[int, int | None] | None) -> str:
    """Return what the timeline's caption says about its window and the sensors left out."""
    win = met.timeline_window(run, window)
    note = ""
    if win.start > 0 or win.end < win.n:
        note = (f" Steps {win.start}–{win.end - 1} of {win.n} are drawn"
                + ("; the rest only repeats the suffix loops." if win.why != "given"
                   else " (--window)."))
    quiet = [s for s in run.sensors if s not in figs.changing_sensors(run)]
    if quiet:
        note += f" Sensors that never change ({', '.join(quiet)}) have no lane."
    return note


def latex_document(title: str, body: str) -> str:
    """Return a standalone LaTeX document around ``body`` (the report's snippets).

    Two columns of 3.5 in and a text width of 7.25 in: figures made for one
    column or the page width are placed at their natural size.
    """
    return ("% made by ltlreact report: compile with pdflatex (or latexmk -pdf) in this folder\n"
            "\\documentclass[10pt,twocolumn]{article}\n"
            "\\usepackage[T1]{fontenc}\n\\usepackage[utf8]{inputenc}\n"
            "\\usepackage{booktabs,graphicx,amssymb}\n"
            "\\usepackage[letterpaper,textwidth=7.25in,textheight=9.4in,columnsep=0.25in]"
            "{geometry}\n"
            "\\usepackage[font=small]{caption}\n"
            "\\setcounter{totalnumber}{6}\\setcounter{dbltopnumber}{3}\n"
            "\\renewcommand{\\topfraction}{0.95}\\renewcommand{\\dbltopfraction}{0.95}\n"
            "\\renewcommand{\\floatpagefraction}{0.7}"
            "\\renewcommand{\\dblfloatpagefraction}{0.7}\n"
            f"\\title{{{tab.latex_escape(title)}}}\n\\author{{ltlreact report}}\n\\date{{}}\n"
            "\\begin{document}\n\\maketitle\n"
            + body + "\\clearpage\n\\end{document}\n")


def _route_bounds_text(monitor: Mapping[str, Any]) -> str:
    """Return what the report says of routes that did not finish within their bounds."""
    status = monitor.get("route_status")
    if not isinstance(status, Mapping):
        return ""
    parts = []
    for name, st in status.items():
        if isinstance(st, Mapping) and st.get("status") == "not finished":
            bound = st.get("bound_s")
            within = f"its bound of {bound:g} s" if isinstance(bound, (int, float)) \
                else "its size bound"
            parts.append(f"the {esc.markdown(str(name))} route did not finish within "
                         f"{within} ({esc.markdown(str(st.get('reason')))})")
    if not parts:
        return ""
    src = monitor.get("verdict_from")
    return "; " + "; ".join(parts) + (
        f"; the verdict comes from the {esc.markdown(str(src))} route" if src in ("spot", "own")
        else "; no route decided Phi: inconclusive" if src is None else
        f"; verdicts from {esc.markdown(str(src))} routes")


def _run_data(run: RunData, monitor: Mapping[str, Any], rows: Sequence[met.QueryRow],
              resp: Sequence[Mapping[str, Any]], eps: Sequence[met.Epoch],
              groups: Sequence[met.GroupInfo]) -> dict[str, Any]:
    """Return what ``report.json`` records of one run."""
    return {
        "dir": str(run.path), "summary": met._thaw(run.summary),
        "monitor": {"verdict": monitor.get("verdict"), "routes": monitor.get("routes"),
                    "verdict_from": monitor.get("verdict_from"),
                    "route_status": met._thaw(monitor.get("route_status") or {}),
                    "safety": len(monitor.get("safety", []))},
        "queries": {q.name: {"group": q.group, "activations": q.activations,
                             "verdict": q.verdict,
                             "monitor_response": dict(q.monitor_response),
                             "plan_response": dict(q.plan_response),
                             "replans": q.replans, "planning_s": dict(q.planning_s)}
                    for q in rows},
        "events": resp, "epochs": [ep.step for ep in eps],
        "groups": {g.name: {"queries": list(g.queries), "robots": list(g.robots)}
                   for g in groups},
        "warnings": list(run.warnings)}


def build_report(inputs: Sequence[str | Path], out: str | Path, *,
                 formats: Sequence[str] = DEFAULT_FORMATS, route: str = "both",
                 spec: str | Path | None = None, command: str | None = None,
                 figure_width: str = "page",
                 window: tuple[int, int | None] | None = None) -> ReportResult:
    """Read ``inputs`` (run, fuzz and benchmark paths) and write the report to ``out``.

    ``route`` is the independent monitor's verdict route for runs without a
    ``monitor.json``; ``spec`` overrides the spec file of every run;
    ``command`` is the command line recorded in the reproducibility block;
    ``figure_width`` is ``column`` (3.5 in) or ``page`` (7 in); ``window``
    the steps ``(start, end)`` of the timelines (default: automatic).
    """
    from ltlreact.report.style import inches

    inches(figure_width)
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ReportInputError(f"unknown format(s) {', '.join(bad) or '(none)'}",
                               hint=f"choose from {','.join(FORMATS)}")
    if not inputs:
        raise ReportInputError("no input directory", hint="pass at least one run directory")
    t0 = time.perf_counter()
    out_dir = check_output_dir(out)
    b = _Builder(out_dir, formats, route, figure_width, window)
    runs: list[RunData] = []
    fuzzes: list[FuzzData] = []
    benches: list[BenchData] = []
    for item in inputs:
        kind = classify(item)
        if kind == "run":
            runs.append(load_run(item, spec=spec))
        elif kind == "fuzz":
            fuzzes.append(load_fuzz(item))
        else:
            benches.extend(load_bench(item))
    names = sorted({r.name for r in runs}) or [Path(str(inputs[0])).name]
    title = "Satisfaction report: " + ", ".join(names)
    b.h(1, title)
    b.p("Made by `ltlreact report` from " + ", ".join(esc.markdown_code(i) for i in inputs)
        + ". "
        "Verdicts come from the independent monitor (`monitors/`, which shares no code with "
        "the planner); the planner's and the simulator's own logs give the timings.")
    taken: set[str] = set()
    judged = [(_label(r.path, taken), r, met.monitor_result(r, route)) for r in runs]
    if judged:
        b.overview(judged)
    for label, r, mon in judged:
        b.run_section(r, label, mon)
    for fz in fuzzes:
        b.fuzz_section(fz, taken)
    if benches:
        b.bench_section(benches, runs)
    cmd = command or ("ltlreact report " + " ".join(shlex.quote(str(i)) for i in inputs)
                      + f" --out {shlex.quote(str(out_dir))} --formats {','.join(formats)}"
                      + (f" --route {route}" if route != "both" else "")
                      + (f" --spec {shlex.quote(str(spec))}" if spec else ""))
    b.repro_section(runs, cmd)
    if "md" in formats:
        b.write("report.md", blk.markdown(b.blocks, formats))
    if "html" in formats:
        b.write("report.html", blk.html_page(b.blocks, title))
    if "tex" in formats:
        body = "".join(b.tex)
        b.write("report-body.tex", "% made by ltlreact report: \\input this file in a paper "
                "that loads booktabs, graphicx and amssymb\n" + body)
        b.write("report.tex", latex_document(title, body))
    b.data["seconds"] = round(time.perf_counter() - t0, 3)
    b.write("report.json", json.dumps(b.data, indent=2, default=str) + "\n")
    return ReportResult(out=out_dir, files=tuple(b.files), data=b.data)

