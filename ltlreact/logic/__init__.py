"""Logic: the Spot adapter and the Büchi automata it produces."""

from ltlreact.logic.buchi import Buchi, BuchiEdge, guard_holds

__all__ = ["Buchi", "BuchiEdge", "guard_holds"]
