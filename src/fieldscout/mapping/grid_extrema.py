"""The extrema of a field sampled on a regular grid (a reconstruction, a posterior mean).

- `grid_extrema`: the local extrema *inside* the grid (a node above its 8 neighbours, of
  persistence at least ``min_prominence``), refined by the vertex of a quadratic fitted to its
  3 x 3 block.
- `edge_extrema`: the extrema on the grid's *boundary*, as `fieldscout.fields.truth` defines
  an extremum on the domain's edge: a boundary node that is a local extremum of the grid with
  the same persistence test, where the field's gradient points out of the box (so it does not
  vanish there). Each is refined along its edge (for a corner node, along both edges) by a
  1-D optimisation of the field within one cell either side, then along the inward
  normal within one cell: when the field still rises inwards there, the extremum lies just
  inside the boundary (an interior one the grid put on its boundary node) and is reported as
  such (``on_edge`` false). The field between the nodes is a caller's ``value`` function (the
  reconstruction itself, a posterior mean) or, without one, a spline of the grid through the
  nodes around the boundary node.

Both take the persistence threshold from the caller: a reconstruction's boundary is
extrapolated (noisier than its inside), and the same threshold keeps its small wiggles out.
"""

from __future__ import annotations

import numpy as np

from ..fields import grid_persistence

__all__ = ["grid_extrema", "edge_extrema"]


def grid_extrema(xs, ys, Z, *, kind: str = "max", min_prominence: float = 0.0) -> np.ndarray:
    """Local extrema of a gridded field inside the grid (3 x 3 neighbourhood, persistence at
    least ``min_prominence``), refined by the vertex of a quadratic fitted to the 3 x 3 block.

    Parameters
    ----------
    xs, ys : array_like, shape (nx,), (ny,)
        The grid's node coordinates (increasing, evenly spaced).
    Z : ndarray, shape (ny, nx)
        ``Z[j, i]`` is the field at ``(xs[i], ys[j])``; NaN nodes are no data.
    kind : {"max", "min"}
    min_prominence : float
        Least persistence (in the units of ``Z``) of an extremum to report.

    Returns
    -------
    ndarray, shape (n, 2)
        The extrema's positions. Boundary nodes are left out (see `edge_extrema`).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(-1.0, 1.0, 41)
    >>> X, Y = np.meshgrid(x, x)
    >>> grid_extrema(x, x, np.exp(-((X - 0.31) ** 2 + Y ** 2))).round(2).tolist()
    [[0.31, 0.0]]
    """
    peak, pers, _ = grid_persistence(np.asarray(Z, dtype=float), kind)
    nx = len(xs)
    out = []
    sgn = 1.0 if kind == "max" else -1.0
    for k, p in zip(peak, pers, strict=True):
        if p < min_prominence:
            continue
        j, i = divmod(int(k), nx)
        if not (0 < i < nx - 1 and 0 < j < len(ys) - 1):
            continue  # on the edge of the grid: `edge_extrema`'s
        blk = sgn * Z[j - 1 : j + 2, i - 1 : i + 2]
        if not np.all(np.isfinite(blk)) or blk[1, 1] < blk.max():
            continue
        hx, hy = xs[1] - xs[0], ys[1] - ys[0]
        gx = (blk[1, 2] - blk[1, 0]) / (2 * hx)
        gy = (blk[2, 1] - blk[0, 1]) / (2 * hy)
        hxx = (blk[1, 2] - 2 * blk[1, 1] + blk[1, 0]) / hx**2
        hyy = (blk[2, 1] - 2 * blk[1, 1] + blk[0, 1]) / hy**2
        hxy = (blk[2, 2] - blk[2, 0] - blk[0, 2] + blk[0, 0]) / (4 * hx * hy)
        H = np.array([[hxx, hxy], [hxy, hyy]])
        try:
            d = -np.linalg.solve(H, [gx, gy])
        except np.linalg.LinAlgError:
            d = np.zeros(2)
        if not np.all(np.abs(d) <= [hx, hy]):
            d = np.zeros(2)
        out.append((xs[i] + d[0], ys[j] + d[1]))
    return np.array(out).reshape(-1, 2)


def edge_extrema(xs, ys, Z, *, kind: str = "max", min_prominence: float = 0.0,
                 value=None) -> tuple[np.ndarray, np.ndarray]:
    """Extrema of a gridded field on the grid's boundary (the domain's edge), refined along it.

    A boundary node counts when it is a local extremum of ``Z`` (8 neighbours) of persistence
    at least ``min_prominence`` (the test `grid_extrema` applies inside). It is refined along
    its edge, within one cell either side (a corner: along both edges, the better kept), on a
    fine 1-D lattice of ``value`` (or of a spline through the nodes near it) polished by a
    parabola, then likewise along the inward normal within one cell.

    Parameters
    ----------
    xs, ys : array_like, shape (nx,), (ny,)
        The grid's node coordinates (increasing, evenly spaced, at least 3 each).
    Z : ndarray, shape (ny, nx)
        ``Z[j, i]`` is the field at ``(xs[i], ys[j])``; NaN nodes are no data.
    kind : {"max", "min"}
    min_prominence : float
        Least persistence (in the units of ``Z``) of an extremum to report.
    value : callable, optional
        ``value(points (m, 2)) -> (m,)``: the field between the nodes (the reconstruction's
        own evaluation, a posterior mean). Default: a spline of ``Z`` through the nodes
        within two cells of the boundary node.

    Returns
    -------
    xy : ndarray, shape (n, 2)
        The extrema's positions.
    on_edge : ndarray of bool, shape (n,)
        True where the extremum lies on the boundary (the field's gradient points out of the
        box there); false where the field rose inwards, so the extremum is within a cell
        inside it (the grid put an interior extremum on its boundary node).

    Examples
    --------
    A Gaussian bump centred beyond the right edge has its maximum over the box on that edge,
    at the bump's height:

    >>> import numpy as np
    >>> x = np.linspace(-1.0, 1.0, 41)
    >>> X, Y = np.meshgrid(x, x)
    >>> xy, on_edge = edge_extrema(x, x, np.exp(-((X - 1.2) ** 2 + (Y - 0.33) ** 2)))
    >>> xy.round(3).tolist(), on_edge.tolist()
    ([[1.0, 0.33]], [True])
    """
    Z = np.asarray(Z, dtype=float)
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    ny, nx = Z.shape
    if nx < 3 or ny < 3:
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    sgn = 1.0 if kind == "max" else -1.0
    peak, pers, _ = grid_persistence(Z, kind)
    out, edge = [], []
    for k, p in zip(peak, pers, strict=True):
        j, i = divmod(int(k), nx)
        if p < min_prominence or (0 < i < nx - 1 and 0 < j < ny - 1):
            continue  # too small, or inside: `grid_extrema`'s
        f = _scalar(value, xs, ys, Z, i, j, sgn)
        if f is None:  # no data beside it: the node itself
            out.append((xs[i], ys[j])), edge.append(True)
            continue
        best = max((_refine(f, xs, ys, i, j, axis) for axis in _edge_axes(i, j, nx, ny)), key=lambda r: r[1])
        out.append(tuple(best[0])), edge.append(best[2])
    return np.array(out, dtype=float).reshape(-1, 2), np.array(edge, dtype=bool)


def _edge_axes(i: int, j: int, nx: int, ny: int) -> list[int]:
    """The axes the boundary node runs along: 0 (x varies, a bottom/top edge), 1 (y varies, a
    side); a corner has both."""
    axes = []
    if j in (0, ny - 1):
        axes.append(0)
    if i in (0, nx - 1):
        axes.append(1)
    return axes


def _scalar(value, xs, ys, Z, i, j, sgn):
    """``f(points (m, 2)) -> sgn * field (m,)``: ``value``, or a spline of the nodes within two
    cells of ``(i, j)`` (cubic where there are enough of them); None when those nodes hold a NaN."""
    if value is not None:
        def f(q):
            v = np.asarray(value(np.asarray(q, dtype=float).reshape(-1, 2)), dtype=float).ravel()
            return np.where(np.isfinite(v), sgn * v, -np.inf)

        return f
    from scipy.interpolate import RectBivariateSpline

    i0, i1 = max(i - 2, 0), min(i + 3, len(xs))
    j0, j1 = max(j - 2, 0), min(j + 3, len(ys))
    patch = Z[j0:j1, i0:i1]
    if not np.all(np.isfinite(patch)):
        return None
    s = RectBivariateSpline(ys[j0:j1], xs[i0:i1], sgn * patch, kx=min(3, j1 - j0 - 1), ky=min(3, i1 - i0 - 1))
    return lambda q: s.ev(q[:, 1], q[:, 0])


#: points a side of the 1-D lattice an edge extremum is refined on (one call of the field per
#: direction: a bounded search would call it point by point, which a posterior makes slow)
LINE = 65


def _best_on(f, point, axis: int, lo: float, hi: float):
    """``(point, score)``: ``point`` moved along ``axis`` within ``[lo, hi]`` to where ``f`` is
    largest: the best of a lattice of ``LINE`` points (which holds both ends: an extremum at a
    corner sits on one), polished by the vertex of the parabola through it and its neighbours
    when that lies between them and is better."""
    t = np.linspace(lo, hi, LINE) if hi > lo else np.array([lo])
    q = np.repeat(np.asarray(point, dtype=float)[None, :], len(t), axis=0)
    q[:, axis] = t
    v = f(q)
    k = int(np.argmax(v))
    best, score = q[k], float(v[k])
    if 0 < k < len(t) - 1 and np.all(np.isfinite(v[k - 1 : k + 2])):
        den = v[k - 1] - 2.0 * v[k] + v[k + 1]
        if den < 0:
            top = best.copy()
            top[axis] = t[k] + 0.5 * (v[k - 1] - v[k + 1]) / den * (t[1] - t[0])
            ft = float(f(top[None, :])[0])
            if ft > score:
                best, score = top, ft
    return best, score


def _refine(f, xs, ys, i, j, axis):
    """The boundary node ``(i, j)`` refined along its edge (``axis``), then inwards along the
    normal; ``(point, score, on_edge)``."""
    grid = (xs, ys)
    h = grid[axis][1] - grid[axis][0]
    node = np.array([xs[i], ys[j]])
    c = node[axis]
    q, fq = _best_on(f, node, axis, max(c - h, grid[axis][0]), min(c + h, grid[axis][-1]))
    normal = 1 - axis
    g = grid[normal]
    hn = g[1] - g[0]
    a, b = (g[0], g[0] + hn) if (i, j)[normal] == 0 else (g[-1] - hn, g[-1])  # one cell inwards
    inner, fi = _best_on(f, q, normal, a, b)
    if np.isclose(inner[normal], q[normal]) or fi <= fq:
        return q, fq, True
    return inner, fi, False
