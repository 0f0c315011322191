"""``gf-cover``'s split of the conjuncts among robots (exact set-cover arithmetic).

Covering counts by inclusion-exclusion modulo primes (:func:`covers`,
:func:`least`, :func:`recover`; Björklund et al., "Set partitioning via
inclusion-exclusion", 2009), the min-sum subset convolution of the
stay-free case (:func:`combine_sum`) and the two-robot min-max split
(:func:`min_max_pair`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ltlreact.errors import NotApplicable
from ltlreact.planner.methods import kernels
from ltlreact.planner.methods.gf_cover.graph import OutOfReach
from ltlreact.planner.methods.gf_cover.plain import combine_sum

__all__ = ["covers", "recover", "combine_sum", "least", "min_max_pair"]


#: The eight largest primes below 2^31: residues multiply within int64, and
#: ``n`` of them decide exactly whether a count below ``2^(30 n)`` is zero.
#: Each is ``2^31 - c`` with ``c < 2^8``, which the kernels reduce without a
#: division (``_kernels._mulmod``).
_PRIMES = (2_147_483_647, 2_147_483_629, 2_147_483_587, 2_147_483_579, 2_147_483_563,
           2_147_483_549, 2_147_483_543, 2_147_483_497)


def _zetas(fams: Sequence[np.ndarray], k: int,
           seen: dict[bytes, np.ndarray] | None = None) -> np.ndarray:
    """Return the zeta transforms of ``fams`` (one row each; equal families once).

    The counts are exact and below ``2^k <= 2^20``, so below every prime of
    :data:`_PRIMES`: the same rows serve every modulus. ``seen`` keeps the
    transforms between calls on the same families.
    """
    if k > 30:
        raise NotApplicable("internal: zeta counts past 2^30")
    K = kernels("gf_cover")
    seen = {} if seen is None else seen
    rows = []
    for fam in fams:
        key = np.packbits(fam).tobytes()
        z = seen.get(key)
        if z is None:
            z = seen[key] = K.zeta_count(fam, k)
        rows.append(z)
    return np.stack(rows) if rows else np.zeros((0, 1 << k), dtype=np.int32)


def _primes_for(zs: np.ndarray, universe: int) -> tuple[int, ...]:
    """Return primes whose product exceeds every count of tuples of union within ``universe``.

    Such a count is at most ``B = prod_i zs[i, universe]`` (each family's
    number of subsets of ``universe``), and each prime exceeds ``2^30``, so
    ``B.bit_length() // 30 + 1`` of them have a product above ``B``: a count
    that is 0 modulo each is 0 (Chinese remainders).
    """
    bound = 1
    for z in zs[:, universe].tolist():
        bound *= int(z)
    need = bound.bit_length() // 30 + 1
    if need > len(_PRIMES):
        raise OutOfReach("too many robots and conjuncts for exact cover counts")
    return _PRIMES[:need]


def covers(fams: Sequence[np.ndarray], universe: int, k: int, *, exact: bool) -> bool:
    """Return whether sets, one from each family (downward closed), can cover ``universe``.

    Counts modulo one prime first: a nonzero count proves a cover. With
    ``exact``, a zero is confirmed modulo enough primes to rule out a
    multiple (otherwise it may be a false "no").
    """
    if not fams:
        return universe == 0
    K = kernels("gf_cover")
    zs = _zetas(fams, k)
    for P in _primes_for(zs, universe) if exact else _PRIMES[:1]:
        if K.cover_total_mod(zs, universe, P) != 0:
            return True
    return False


def recover(fams: Sequence[np.ndarray], universe: int, k: int) -> list[int]:
    """Return one set per family, disjoint, with union ``universe`` (a cover must exist)."""
    K = kernels("gf_cover")
    size = 1 << k
    idx = np.arange(size, dtype=np.int64)
    pop = np.zeros(size, dtype=np.int64)
    for b in range(k):
        pop += (idx >> b) & 1
    out: list[int] = []
    rest = universe
    seen: dict[bytes, np.ndarray] = {}
    for i in range(len(fams) - 1):
        later = fams[i + 1:]
        subs = idx[(idx & ~rest) == 0]
        cov = np.zeros(size, dtype=np.bool_)
        zs = _zetas(later, k, seen)
        for P in _primes_for(zs, size - 1):
            cov |= K.union_counts_mod(zs, k, P) != 0
            ok = fams[i][subs] & cov[rest ^ subs]
            if ok.any():
                s = int(subs[np.argmax(np.where(ok, pop[subs], -1))])
                out.append(s)
                rest ^= s
                break
        else:
            raise NotApplicable("internal: recovery failed")
    if not fams[-1][rest]:
        raise NotApplicable("internal: recovery failed")
    out.append(rest)
    return out


def least(n: int, fams_at: Callable[[int], list[np.ndarray]], full: int, k: int,
          hint: int | None = None) -> int:
    """Return the least ``i < n`` whose families cover ``full`` (monotone in ``i``; ``n - 1`` does).

    Bisection on counts modulo one prime (a "yes" is a proof); the answer's
    minimality is then confirmed exactly at ``i - 1``, and the bisection
    redone exactly in the (unlikely) case a "no" was wrong. ``hint`` (a
    guess, such as the answer of a similar earlier question) only orders
    the probes: the search gallops from it (``hint``, then steps of 1, 2,
    4, .. away) before bisecting, and the answer is the same with or
    without it.
    """
    for exact in (False, True):
        lo, hi = 0, n - 1
        if hint is not None and 0 <= hint < n - 1:
            if covers(fams_at(hint), full, k, exact=exact):
                hi, step = hint, 1
                while hi - step >= lo:
                    probe = hi - step
                    if covers(fams_at(probe), full, k, exact=exact):
                        hi, step = probe, step * 2
                    else:
                        lo = probe + 1
                        break
            else:
                lo, step = hint + 1, 1
                while lo + step - 1 < hi:
                    probe = lo + step - 1
                    if covers(fams_at(probe), full, k, exact=exact):
                        hi = probe
                        break
                    lo, step = probe + 1, step * 2
        while lo < hi:
            mid = (lo + hi) // 2
            if covers(fams_at(mid), full, k, exact=exact):
                hi = mid
            else:
                lo = mid + 1
        if lo == 0 or not covers(fams_at(lo - 1), full, k, exact=True):
            return lo
    raise NotApplicable("internal: exact bisection inconsistent")


def min_max_pair(a: np.ndarray, b: np.ndarray, full: int) -> tuple[int, int]:
    """Return ``min over S of max(a[S], b[full ^ S])`` and an ``S`` attaining it."""
    idx = np.arange(full + 1)
    v = np.maximum(a, b[full ^ idx])
    s = int(np.argmin(v))
    return int(v[s]), s
