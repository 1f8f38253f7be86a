"""0-dimensional persistence of a gridded field's superlevel sets (union-find merge tree).

Nodes are added from the highest value down, each joined to its already-added 8-neighbours;
when two components meet, the one with the lower peak dies there (elder rule), and its peak's
persistence is its height above the node where it merged. The component that never dies (the
grid's highest node) gets its height above the lowest finite node. NaN nodes are left out, so
the domain is the grid's finite part and an extremum on its edge counts like any other.
Minima are the maxima of ``-Z``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["grid_persistence"]


def grid_persistence(Z: np.ndarray, kind: str = "max") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(peak, persistence, merge)`` flat indices and heights of every grid maximum (minimum).

    ``peak[m]`` is the flat index of a local maximum (8-neighbours, ties broken by index order),
    ``persistence[m]`` its height above the level where its superlevel component merges into a
    higher one, and ``merge[m]`` the flat index of that merging node (-1 for the highest peak,
    whose persistence is measured down to the lowest finite node). For ``kind="min"`` heights are
    depths: the same for ``-Z``.

    Examples
    --------
    Two grid maxima, 3 and 2: the lower merges into the higher at level 0:

    >>> import numpy as np
    >>> from fieldscout.fields import grid_persistence
    >>> Z = np.array([[0, 1, 0, 0, 0], [0, 3, 0, 2, 0], [0, 0, 0, 0, 0.0]])
    >>> grid_persistence(Z)
    (array([8, 6]), array([2., 3.]), array([ 2, -1]))
    """
    z = np.asarray(Z, dtype=float)
    if z.ndim != 2:
        raise ValueError(f"Z must be a 2-D grid, got shape {z.shape}")
    z = np.where(np.isfinite(z), z if kind == "max" else -z, -np.inf)
    order = np.argsort(-z, axis=None, kind="stable").astype(np.int64)
    return _merge_tree(z.ravel(), order, z.shape[0], z.shape[1])


@nb.njit(cache=True)
def _find(parent, i):
    root = i
    while parent[root] != root:
        root = parent[root]
    while parent[i] != root:
        nxt = parent[i]
        parent[i] = root
        i = nxt
    return root


@nb.njit(cache=True)
def _merge_tree(flat, order, ny, nx):
    n = flat.size
    parent = np.full(n, -1, dtype=np.int64)
    peak = np.full(n, -1, dtype=np.int64)
    out_i = np.empty(n, dtype=np.int64)
    out_v = np.empty(n)
    out_s = np.empty(n, dtype=np.int64)
    m = 0
    lowest = np.inf
    for i in order:
        if not np.isfinite(flat[i]):
            break
        lowest = flat[i]
        parent[i] = i
        peak[i] = i
        r = i // nx
        c = i % nx
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr = r + dr
                cc = c + dc
                if (dr != 0 or dc != 0) and 0 <= rr < ny and 0 <= cc < nx:
                    j = rr * nx + cc
                    if parent[j] < 0:
                        continue
                    a = _find(parent, i)
                    b = _find(parent, j)
                    if a == b:
                        continue
                    # on a tie the component holding the newcomer yields: a flat top is one peak
                    if flat[peak[a]] <= flat[peak[b]]:
                        lo, hi = a, b
                    else:
                        lo, hi = b, a
                    if peak[lo] != i:  # a real component dies here (not the newcomer itself)
                        out_i[m] = peak[lo]
                        out_v[m] = flat[peak[lo]] - flat[i]
                        out_s[m] = i
                        m += 1
                    parent[lo] = hi
    seen = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if parent[i] >= 0:
            rt = _find(parent, i)
            if not seen[rt]:
                seen[rt] = True
                out_i[m] = peak[rt]
                out_v[m] = flat[peak[rt]] - lowest
                out_s[m] = -1
                m += 1
    return out_i[:m], out_v[:m], out_s[:m]
