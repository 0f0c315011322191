"""The bounds that keep reading and checking a spec finite and small.

>>> Limits().max_bytes, Limits(max_robots=4).max_robots
(1048576, 4)
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Limits"]


@dataclass(frozen=True)
class Limits:
    """Bounds that keep checking (and planning) a spec finite and small."""

    max_bytes: int = 1 << 20
    max_yaml_nodes: int = 200_000
    max_cells: int = 250_000
    max_graph_edges: int = 1_000_000
    max_robots: int = 64
    max_propositions: int = 4096
    max_sensors: int = 1024
    max_queries: int = 512
    max_formula_chars: int = 4096
    max_events: int = 100_000
    translate_timeout: float = 20.0
    translate_memory_mb: int = 1024
