"""Logic: the one adapter around Spot, and the automata and conditions it hands out.

- :mod:`ltlreact.logic.spot_adapter`: parsing, canonical printing,
  fragment matching and (time- and memory-limited) translation; the only
  module of ltlreact that imports ``spot``;
- :mod:`ltlreact.logic.buchi`: :class:`Buchi`, a transition-based Büchi
  automaton as plain data (DNF guards);
- :mod:`ltlreact.logic.boolexpr`: compiled Boolean conditions on sensors
  (the queries' ``psi``);
- :mod:`ltlreact.logic.translation_cache`: Spot's translations kept on disk
  per formula text, options and Spot version (no Spot import there).

May import: ``ltlreact.errors``, ``ltlreact.children`` (limited
translation runs in a child process) and ``ltlreact.fileio`` (the cache's
atomic writes); everything else sits above it.
"""

from ltlreact.logic.buchi import Buchi, BuchiEdge, guard_holds

__all__ = ["Buchi", "BuchiEdge", "guard_holds"]
