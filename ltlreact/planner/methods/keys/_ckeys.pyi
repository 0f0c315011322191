"""Type stub of the C kernel of the keys search (``_ckeys.c``; see :mod:`.native`)."""

from array import array

from typing_extensions import Buffer

__all__ = ["explore", "cycle", "key_paths", "bfs", "ABI"]

ABI: int

def explore(radix: Buffer, gbase: Buffer, grp_ptr: Buffer, grp_mask: Buffer, opt_ptr: Buffer,
            o_new: Buffer, o_cost: Buffer, o_rs: Buffer, o_ready: Buffer, pos_r: Buffer,
            pos_b: Buffer, pos_tgt: Buffer, pos_pend: Buffer, letters: Buffer, step_ok: Buffer,
            pl_row: Buffer, pl_pre: Buffer, pl_per: Buffer, pe_ptr: Buffer, pe_q2: Buffer,
            pe_acc: Buffer, pe_t: Buffer, pe_long: Buffer, left0: Buffer, init_q: Buffer,
            nq: int, max_states: int, deadline: float, /,
            ) -> tuple[int, array[int], array[int], array[int], array[int], array[int],
                       array[int], array[int], array[int], array[int], array[int]]: ...

def cycle(ptr: Buffer, dst: Buffer, cost: Buffer, acc: Buffer, d0: Buffer, pending: Buffer,
          tgts: Buffer, fars: Buffer, n: int, kmax: int, /,
          ) -> tuple[bool, int, array[int], array[int]]: ...

def key_paths(nbr_ptr: Buffer, nbr: Buffer, is_target: Buffer, sources: Buffer, /,
              ) -> tuple[array[int], array[int], array[int], array[int], array[int]]: ...

def bfs(nbr_ptr: Buffer, nbr: Buffer, source: int, /) -> tuple[array[int], array[int]]: ...
