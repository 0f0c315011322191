"""Seeded scalability scenarios after Table III of Singh & Saha (Sec. IV-C).

A WS x WS grid split in 4 quadrants with a few seeded random obstacles (all
free cells stay connected). Per quadrant q: k UGVs ``ugv{q}_{j}`` (battery
sensor ``b{q}_{j}``, charger ``g{q}_{j}`` where it starts), 4 patrol points
``a{q}_1..a{q}_4``, a sensor ``intrusion{q}`` with a location and the
proposition ``follow{q}`` next to it. m UAVs ``uav{j}`` (battery ``bu{j}``,
charger ``gu{j}``) and P shared UAV patrol points ``u1..uP``. Queries per
quadrant: ``patrol{q}``, ``follow{q}``, ``charge{q}_{j}``; for the UAVs
``patrol_uav`` and ``charge_uav{j}``. The five rows of Table III, then two
stretch rows past the paper (:data:`STRETCH_ROWS`):

>>> [(r.name, r.sensors, r.propositions) for r in ROWS]  # doctest: +NORMALIZE_WHITESPACE
[('ws20_4+1', 9, 31), ('ws20_8+2', 14, 36), ('ws40_4+1', 9, 41), ('ws40_8+2', 14, 46),
 ('ws40_12+4', 20, 52)]
>>> [(r.name, r.sensors, r.propositions) for r in STRETCH_ROWS]
[('ws60_16+6', 26, 58), ('ws80_24+8', 36, 68)]
>>> spec = scenario("ws20_4+1", seed=1)
>>> len(spec["sensors"]), len(spec["propositions"]), len(spec["queries"])
(9, 31, 14)
"""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ltlreact.errors import LtlreactError

__all__ = ["Row", "ROWS", "STRETCH_ROWS", "DEFAULT_SEED", "row", "scenario", "write_scenarios",
           "write_stretch"]

#: The seed of the files in examples/scalability/.
DEFAULT_SEED = 2024

Cell = tuple[int, int]


@dataclass(frozen=True)
class Row:
    """One row of Table III: workspace size, robots, and the paper's counts and time."""

    name: str
    ws: int
    ugvs_per_quadrant: int
    uavs: int
    uav_points: int
    obstacles: int
    paper_pt_s: float

    @property
    def robots(self) -> str:
        """Return the paper's ``#R`` column (UGVs + UAVs)."""
        return f"{4 * self.ugvs_per_quadrant}+{self.uavs}"

    @property
    def sensors(self) -> int:
        """Return the ``#K`` column: one battery per robot, one intrusion per quadrant."""
        return 4 * self.ugvs_per_quadrant + self.uavs + 4

    @property
    def propositions(self) -> int:
        """Return the ``#AP`` column: chargers, 5 per quadrant (patrol, follow), UAV points."""
        return 4 * self.ugvs_per_quadrant + self.uavs + 4 * 5 + self.uav_points


ROWS: tuple[Row, ...] = (
    Row("ws20_4+1", 20, 1, 1, 6, 12, 0.12),
    Row("ws20_8+2", 20, 2, 2, 6, 12, 0.27),
    Row("ws40_4+1", 40, 1, 1, 16, 40, 0.11),
    Row("ws40_8+2", 40, 2, 2, 16, 40, 1.11),
    Row("ws40_12+4", 40, 3, 4, 16, 40, 15.26),
)

#: Rows past the paper (no paper figure: ``paper_pt_s`` is NaN), kept apart
#: from :data:`ROWS`; their specs live in examples/scalability/stretch/.
STRETCH_ROWS: tuple[Row, ...] = (
    Row("ws60_16+6", 60, 4, 6, 16, 90, float("nan")),
    Row("ws80_24+8", 80, 6, 8, 16, 160, float("nan")),
)


def row(name: str) -> Row:
    """Return the row called ``name`` (e.g. ``"ws40_8+2"``)."""
    for r in ROWS + STRETCH_ROWS:
        if r.name == name:
            return r
    raise LtlreactError(f"unknown scenario row {name!r}",
                        hint=f"use one of {', '.join(r.name for r in ROWS + STRETCH_ROWS)}")


def _connected(free: set[Cell]) -> bool:
    if not free:
        return True
    first = next(iter(free))
    seen = {first}
    todo = deque([first])
    while todo:
        x, y = todo.popleft()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n in free and n not in seen:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(free)


def _quadrants(ws: int) -> list[tuple[range, range]]:
    h = ws // 2
    lo, hi = range(0, h), range(h, ws)
    return [(lo, hi), (hi, hi), (lo, lo), (hi, lo)]  # q1 top-left, q2 top-right, q3, q4


def _pick(rng: random.Random, cells: Iterable[Cell], used: set[Cell]) -> Cell:
    options = sorted(set(cells) - used)
    c = rng.choice(options)
    used.add(c)
    return c


def _cell(c: Cell) -> list[int]:
    return [c[0], c[1]]


def scenario(name: str, *, seed: int = DEFAULT_SEED) -> dict[str, Any]:
    """Return the spec (a YAML-ready dict, docs/spec-format.md) of Table III row ``name``."""
    r = row(name)
    rng = random.Random(f"{name}:{seed}")
    ws = r.ws
    used: set[Cell] = set()
    robots: dict[str, Any] = {}
    props: dict[str, Any] = {}
    sensors: dict[str, Any] = {}
    queries: list[dict[str, str]] = []
    environment: dict[str, Any] = {}
    for q, (xs, ys) in enumerate(_quadrants(ws), start=1):
        quadrant = [(x, y) for x in xs for y in ys]
        ugvs = [f"ugv{q}_{j}" for j in range(1, r.ugvs_per_quadrant + 1)]
        batteries = [f"b{q}_{j}" for j in range(1, r.ugvs_per_quadrant + 1)]
        for j, u in enumerate(ugvs, start=1):
            start = _pick(rng, quadrant, used)
            robots[u] = {"start": _cell(start), "motion": 4, "move_cost": 1, "stay_cost": 0,
                         "layer": "ground"}
            props[f"g{q}_{j}"] = {"cells": [_cell(start)], "robots": [u]}
        for i in range(1, 5):
            props[f"a{q}_{i}"] = {"cells": [_cell(_pick(rng, quadrant, used))], "robots": ugvs}
        props[f"follow{q}"] = {"near_sensor": f"intrusion{q}", "robots": ugvs}
        for j, b in enumerate(batteries, start=1):
            sensors[b] = True
            environment[b] = {"normal": True,
                              "response": [{"prop": f"g{q}_{j}", "robots": [ugvs[j - 1]],
                                            "stay": 3}]}
        loc = _pick(rng, quadrant, used)
        sensors[f"intrusion{q}"] = {"initial": False, "location": _cell(loc)}
        environment[f"intrusion{q}"] = {"normal": False,
                                        "response": [{"prop": f"follow{q}", "stay": 2}]}
        all_ok = " & ".join(batteries)
        some_ok = " | ".join(batteries)
        queries.append({"name": f"patrol{q}",
                        "when": f"({all_ok}) | (({some_ok}) & !intrusion{q})",
                        "then": " & ".join(f"F a{q}_{i}" for i in range(1, 5))})
        queries.append({"name": f"follow{q}", "when": f"({some_ok}) & intrusion{q}",
                        "then": f"F follow{q}"})
        for j, b in enumerate(batteries, start=1):
            queries.append({"name": f"charge{q}_{j}", "when": f"!{b}", "then": f"F g{q}_{j}"})
    everywhere = [(x, y) for x in range(ws) for y in range(ws)]
    uavs = [f"uav{j}" for j in range(1, r.uavs + 1)]
    for j, u in enumerate(uavs, start=1):
        start = _pick(rng, everywhere, used)
        robots[u] = {"start": _cell(start), "motion": 8, "move_cost": 1, "stay_cost": 1,
                     "layer": "air"}
        props[f"gu{j}"] = {"cells": [_cell(start)], "robots": [u]}
        sensors[f"bu{j}"] = True
        environment[f"bu{j}"] = {"normal": True,
                                 "response": [{"prop": f"gu{j}", "robots": [u], "stay": 3}]}
    for i in range(1, r.uav_points + 1):
        props[f"u{i}"] = {"cells": [_cell(_pick(rng, everywhere, used))], "robots": uavs}
    queries.append({"name": "patrol_uav", "when": " | ".join(f"bu{j}" for j in range(
        1, r.uavs + 1)), "then": " & ".join(f"F u{i}" for i in range(1, r.uav_points + 1))})
    for j in range(1, r.uavs + 1):
        queries.append({"name": f"charge_uav{j}", "when": f"!bu{j}", "then": f"F gu{j}"})
    # obstacles: seeded, never on a used cell, never disconnecting the free cells
    free = set(everywhere)
    blocked: list[Cell] = []
    candidates = sorted(free - used)
    rng.shuffle(candidates)
    for c in candidates:
        if len(blocked) == r.obstacles:
            break
        free.discard(c)
        if _connected(free):
            blocked.append(c)
        else:
            free.add(c)
    return {
        "version": 1,
        "name": f"table3-{name}-seed{seed}",
        "workspace": {"grid": {"size": [ws, ws], "obstacles": [_cell(c) for c in sorted(blocked)]}},
        "robots": robots,
        "propositions": props,
        "sensors": sensors,
        "queries": queries,
        "environment": environment,
    }


def write_scenarios(outdir: str | Path, *, seed: int = DEFAULT_SEED) -> list[Path]:
    """Write ``<row>.yaml`` for every row of :data:`ROWS` into ``outdir``; return the paths."""
    return _write(outdir, ROWS, seed)


def write_stretch(outdir: str | Path, *, seed: int = DEFAULT_SEED) -> list[Path]:
    """Write ``<row>.yaml`` for every row of :data:`STRETCH_ROWS` into ``outdir``."""
    return _write(outdir, STRETCH_ROWS, seed)


def _write(outdir: str | Path, rows: tuple[Row, ...], seed: int) -> list[Path]:
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for r in rows:
        spec = scenario(r.name, seed=seed)
        stretch = r in STRETCH_ROWS
        what = "Stretch row" if stretch else "Table III row"
        fn = "write_stretch" if stretch else "write_scenarios"
        header = (f"# {what} {r.name} (WS {r.ws}, #R {r.robots}, #K {r.sensors}, "
                  f"#AP {r.propositions}){'' if stretch else ' of Singh & Saha'}.\n"
                  f"# Generated by ltlreact.scenarios.{fn}(seed={seed}); "
                  "do not edit by hand.\n")
        path = out / f"{r.name}.yaml"
        path.write_text(header + yaml.safe_dump(spec, sort_keys=False, default_flow_style=None,
                                                width=100), encoding="utf-8")
        paths.append(path)
    return paths
