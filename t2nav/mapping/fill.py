"""The cells of a polygon by scanlines: exactly what ``skimage.draw.polygon`` returns, faster.

The occupancy map fills the free-space fan of each frame (:class:`~t2nav.mapping.occupancy.
OccupancyMap`). ``skimage.draw.polygon`` tests every cell of the fan's bounding box against
every edge (O'Rourke's crossing test with on-edge and on-vertex cells included); the box is
mostly empty, so :func:`polygon_window` decides the same cells row by row:

- an edge ``(i - 1, i)`` crosses row ``y`` to the right (``r``) when exactly one of its ends
  lies above the row, to the left (``l``) when exactly one lies below it; a cell ``x`` of the
  row counts a right crossing when ``v(x) = ((x_i - x)(y_j - y) - (x_j - x)(y_i - y)) /
  ((y_j - y) - (y_i - y)) > 0``, a left one when ``v(x) < 0`` (``j = i - 1``);
- the cell is drawn when its right or its left crossings are odd, or it lies on a vertex
  (within 1e-12);
- ``v(x)`` is, up to rounding, ``v(0) - x``: every cell farther than 1e-9 from ``v(0)`` takes
  that sign (the rounding error is below 1e-11 for maps of a few thousand cells), and the
  cells closer than that are evaluated with the same arithmetic as scikit-image's.

Inputs with non-finite coordinates go to scikit-image itself. ``tests/test_mapping_fill.py``
compares the cells with scikit-image's on random, integer-valued and degenerate polygons.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np
from skimage.draw import polygon as sk_polygon

__all__ = ["polygon_window"]

#: Cells this close to a vertex are on it (scikit-image's tolerance).
VERTEX_EPS = 1e-12
#: Cells this close to a crossing are evaluated exactly.
BAND = 1e-9


def _fallback(y, x, shape):
    rr, cc = sk_polygon(y, x, shape=shape)
    if len(rr) == 0:
        return 0, 0, np.zeros((0, 0), dtype=bool)
    r0, c0 = int(rr.min()), int(cc.min())
    mask = np.zeros((int(rr.max()) - r0 + 1, int(cc.max()) - c0 + 1), dtype=bool)
    mask[rr - r0, cc - c0] = True
    return r0, c0, mask


def _toggles(y0, y1, xi, xj, xc, c0, w):
    """(row, edge, col, v(col)) of the cells within :data:`BAND` of a crossing ``xc``."""
    rr, ee = np.nonzero(np.isfinite(xc))
    out = []
    for x in (np.floor(xc[rr, ee]), np.ceil(xc[rr, ee])):
        near = np.abs(x - xc[rr, ee]) <= BAND
        inside = (x >= c0) & (x < c0 + w)
        k = near & inside
        if not k.any():
            continue
        r, e, xx = rr[k], ee[k], x[k]
        a0, a1 = xi[e] - xx, xj[e] - xx
        b0, b1 = y0[r, e], y1[r, e]
        v = (a0 * b1 - a1 * b0) / (b1 - b0)
        out.append((r, e, xx, v))
    return out


def polygon_window(rows, cols, shape):
    """The cells of the polygon with vertices ``(rows[i], cols[i])`` inside ``shape``.

    Parameters
    ----------
    rows, cols : (n,) float, vertex coordinates in cells (row, col)
    shape : (H, W), the grid; cells outside it are not returned

    Returns
    -------
    (r0, c0, mask) with mask (h, w) bool: cell ``(r0 + i, c0 + j)`` is drawn when
    ``mask[i, j]``; the cells are those of ``skimage.draw.polygon(rows, cols, shape)``.

    Introduced in notebook 05.
    """
    y = np.ascontiguousarray(rows, dtype=np.float64)
    x = np.ascontiguousarray(cols, dtype=np.float64)
    if y.shape != x.shape or y.ndim != 1:
        raise ValueError(f"polygon_window: rows {y.shape} and cols {x.shape} must be (n,)")
    empty = (0, 0, np.zeros((0, 0), dtype=bool))
    if len(y) == 0:
        return empty
    if not (np.isfinite(y).all() and np.isfinite(x).all()):
        return _fallback(y, x, shape)
    H, W = int(shape[0]), int(shape[1])
    r0, r1 = int(max(0.0, y.min())), min(int(np.ceil(y.max())), H - 1)
    c0, c1 = int(max(0.0, x.min())), min(int(np.ceil(x.max())), W - 1)
    if r1 < r0 or c1 < c0:
        return empty
    h, w = r1 - r0 + 1, c1 - c0 + 1
    ry = np.arange(r0, r1 + 1, dtype=np.float64)[:, None]
    y0 = y[None, :] - ry  # (h, n): vertex i relative to the row
    y1 = np.roll(y0, 1, axis=1)  # vertex i - 1
    xi, xj = x, np.roll(x, 1)
    right = (y0 > 0) != (y1 > 0)
    left = (y0 < 0) != (y1 < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = np.where(right | left, (xi * y1 - xj * y0) / (y1 - y0), np.nan)
    if not np.isfinite(xc[right | left]).all():
        return _fallback(y, x, shape)
    # far-field counts: right crossings of cells x < v(0), left ones of cells x > v(0)
    size = h * (w + 1)
    rr, ee = np.nonzero(right)
    stop = np.clip(np.ceil(xc[rr, ee]) - c0, 0, w).astype(np.int64)
    flips_r = np.bincount(rr * (w + 1), minlength=size) + np.bincount(
        rr * (w + 1) + stop, minlength=size
    )
    rr, ee = np.nonzero(left)
    start = np.clip(np.floor(xc[rr, ee]) + 1 - c0, 0, w).astype(np.int64)
    flips_l = np.bincount(rr * (w + 1) + start, minlength=size)
    # parity of the crossings right of / left of each cell: a running XOR along the row
    flips = np.stack([flips_r, flips_l]).reshape(2, h, w + 1)[:, :, :w]
    odd = (np.cumsum(flips, axis=2) & 1).astype(bool)
    # cells within BAND of a crossing: the exact sign, toggling the parity where it differs
    for side, sel in ((0, right), (1, left)):
        xs = np.where(sel, xc, np.nan)
        for r, e, xx, v in _toggles(y0, y1, xi, xj, xs, c0, w):
            far = xx < xs[r, e] if side == 0 else xx > xs[r, e]
            exact = v > 0 if side == 0 else v < 0
            flip = far != exact
            if flip.any():
                np.logical_xor.at(odd[side], (r[flip], (xx[flip] - c0).astype(np.int64)), True)
    mask = odd[0] | odd[1]
    # cells on a vertex
    vr, vc = np.rint(y), np.rint(x)
    dy, dx = y - vr, x - vc
    on = (-VERTEX_EPS < dx) & (dx < VERTEX_EPS) & (-VERTEX_EPS < dy) & (dy < VERTEX_EPS)
    on &= (vr >= r0) & (vr <= r1) & (vc >= c0) & (vc <= c1)
    mask[(vr[on] - r0).astype(np.int64), (vc[on] - c0).astype(np.int64)] = True
    return r0, c0, mask
