"""The bounds that keep reading and checking a spec finite and small (docs/spec-format.md).

Each bound is checked by the reader before any step whose cost grows faster
than the text (recursion, Spot, an integer conversion, the file system), and
going past it is a located :class:`~ltlreact.errors.SpecError`.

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
    #: collections in collections (YAML), and operators in operators (a formula)
    max_depth: int = 200
    #: characters of one integer in YAML (Python refuses decimals of over 4,300 digits)
    max_int_chars: int = 100
    #: characters of the ``events`` path, and bytes of each of its components
    max_path_chars: int = 1024
    max_name_bytes: int = 255
    max_cells: int = 250_000
    max_graph_edges: int = 1_000_000
    max_robots: int = 64
    max_propositions: int = 4096
    max_sensors: int = 1024
    max_queries: int = 512
    max_formula_chars: int = 4096
    max_events: int = 100_000
    translate_timeout: float = 20.0
    #: seconds the product-emptiness check of ``ltlreact check`` may take over all queries;
    #: the queries it does not reach are reported as notes ("not concluded")
    product_check_s: float = 6.0
    translate_memory_mb: int = 1024
    #: whether a path named in a spec (``events``) may lead outside the spec's folder tree;
    #: off, so that a spec cannot make ltlreact read (and report on) any file of the machine
    allow_outside_paths: bool = False
