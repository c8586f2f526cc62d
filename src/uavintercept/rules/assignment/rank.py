"""Each defender's place among those assigned the same attacker (SPEC 11.3): a stable
O(N log N) ranking of the rows by (column, intercept time, index).
"""

from __future__ import annotations

from uavintercept.compile.jit import njit


@njit(cache=True)
def sorts_before(tau, col_of, r, s) -> bool:
    """Row r sorts before row s: by column, then by intercept time, then by index."""
    cr, cs = col_of[r], col_of[s]
    if cr != cs:
        return cr < cs
    tr, ts = tau[r, cr], tau[s, cs]
    if tr != ts:
        return tr < ts
    return r < s


@njit(cache=True)
def rank_rows(b, tau, nR, rows, col_of, order, merge, rank) -> None:
    """rank[b, rows[r]]: row r's place among the rows of its column ``col_of[r]`` by
    ``tau`` (a bottom-up merge sort of the rows by (column, tau, index), O(N log N))."""
    for r in range(nR):
        order[r] = r
    width = 1
    while width < nR:
        lo = 0
        while lo < nR:
            mid, hi = min(lo + width, nR), min(lo + 2 * width, nR)
            p, q = lo, mid
            for k in range(lo, hi):
                if p < mid and (q >= hi or not sorts_before(tau, col_of, order[q], order[p])):
                    merge[k] = order[p]
                    p += 1
                else:
                    merge[k] = order[q]
                    q += 1
            lo = hi
        for k in range(nR):
            order[k] = merge[k]
        width *= 2
    place = 0
    for k in range(nR):
        r = order[k]
        if k > 0 and col_of[order[k - 1]] != col_of[r]:
            place = 0
        rank[b, rows[r]] = place
        place += 1
