"""Segment-against-triangles queries for the proxy, with a uniform-grid broad phase.

All in one frame (the haptic frame, m). Triangles are precomputed as numpy arrays: unit normal
``n`` and plane offset ``d`` (n . x = d on the plane), and three in-plane edge normals per
triangle pointing inwards, so "x inside triangle" is three dot products. The grid maps each
cell to the triangles whose bounding box overlaps it, so a query tests only the handful of
triangles near the segment; ``use_grid=False`` tests all triangles (the benchmark's baseline).
"""

import numpy as np

#: A crossing must start at or in front of the plane and end this far behind it [m].
PLANE_TOLERANCE = 1e-9
#: Points this close outside a triangle's edge still hit it, so the proxy cannot slip
#: through the seam between two neighbouring triangles [m].
EDGE_TOLERANCE = 1e-8


class UniformGrid:
    """Cells of ``cell_size`` [m] over the triangles' bounding box; cell -> triangle indices."""

    def __init__(self, triangles, cell_size):
        lo = triangles.min(axis=(0, 1)) - cell_size
        hi = triangles.max(axis=(0, 1)) + cell_size
        self.origin = lo
        self.cell_size = float(cell_size)
        self.shape = np.maximum(np.ceil((hi - lo) / cell_size).astype(int), 1)
        cells = {}
        t_lo = np.floor((triangles.min(axis=1) - lo) / cell_size).astype(int)
        t_hi = np.floor((triangles.max(axis=1) - lo) / cell_size).astype(int)
        for k, (a, b) in enumerate(zip(t_lo, t_hi, strict=False)):
            for i in range(a[0], b[0] + 1):
                for j in range(a[1], b[1] + 1):
                    for m in range(a[2], b[2] + 1):
                        cells.setdefault((i, j, m), []).append(k)
        self.cells = {key: np.array(v, dtype=np.int64) for key, v in cells.items()}
        self._empty = np.zeros(0, dtype=np.int64)

    def candidates(self, start, end):
        """Indices of triangles that may touch the segment start-end (each (3,), m)."""
        lo = ((np.minimum(start, end) - self.origin) // self.cell_size).astype(int)
        hi = ((np.maximum(start, end) - self.origin) // self.cell_size).astype(int)
        i0, j0, k0 = (max(v, 0) for v in lo.tolist())
        i1, j1, k1 = (min(v, n - 1) for v, n in zip(hi.tolist(), self.shape.tolist(), strict=True))
        if i0 > i1 or j0 > j1 or k0 > k1:
            return self._empty
        if i0 == i1 and j0 == j1 and k0 == k1:  # the usual case: a short step in one cell
            return self.cells.get((i0, j0, k0), self._empty)
        found = [
            self.cells[key]
            for i in range(i0, i1 + 1)
            for j in range(j0, j1 + 1)
            for k in range(k0, k1 + 1)
            if (key := (i, j, k)) in self.cells
        ]
        if not found:
            return self._empty
        # duplicates are harmless: the same triangle gives the same crossing
        return found[0] if len(found) == 1 else np.concatenate(found)


class TriangleCollider:
    """First crossing of a segment through the front side of any triangle.

    ``triangles`` (M, 3, 3) [m] with outward (counter-clockwise) winding; ``object_ids`` (M,)
    says which scene object each triangle belongs to. ``cell_size`` [m] of the grid, or
    ``use_grid=False`` for the all-triangles test.
    """

    def __init__(self, triangles, object_ids, cell_size=0.004, use_grid=True):
        t = np.asarray(triangles, dtype=float)
        e = np.roll(t, -1, axis=1) - t  # edges v0->v1, v1->v2, v2->v0
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        self.triangles = t
        self.normals = n
        self.offsets = np.einsum("ij,ij->i", n, t[:, 0])
        m = np.cross(n[:, None, :], e)  # in-plane, pointing inside the triangle
        m /= np.linalg.norm(m, axis=2, keepdims=True)
        self.edge_normals = m
        self.edge_offsets = np.einsum("ijk,ijk->ij", m, t)
        self.object_ids = np.asarray(object_ids, dtype=np.int64)
        self.grid = UniformGrid(t, cell_size) if use_grid else None
        self._all = np.arange(len(t))
        cells = self.grid.cells.values() if self.grid is not None else [self._all]
        self._cell_planes = {id(a): (a, self.normals[a], self.offsets[a]) for a in cells}

    def _planes(self, idx):
        """(indices, normals (k, 3), offsets (k,)) of candidate triangles; precomputed for each
        grid cell so the usual single-cell query gathers nothing."""
        cached = self._cell_planes.get(id(idx))
        if cached is not None and cached[0] is idx:
            return cached
        return idx, self.normals[idx], self.offsets[idx]

    def first_hit(self, start, end, skip=()):
        """(t, index) of the first front-side crossing of start + t (end - start), t in [0, 1],
        or None. Triangles in ``skip`` (indices) are ignored."""
        idx = self.grid.candidates(start, end) if self.grid is not None else self._all
        if len(idx) == 0:
            return None
        idx, n, d = self._planes(idx)
        s0 = n @ start - d
        s1 = n @ end - d
        crossing = np.flatnonzero((s0 >= -PLANE_TOLERANCE) & (s1 < -PLANE_TOLERANCE))
        if len(crossing) == 0:
            return None
        hits, s0, s1 = idx[crossing], s0[crossing], s1[crossing]
        t = np.minimum(np.maximum(s0 / (s0 - s1), 0.0), 1.0)
        points = start + t[:, None] * (end - start)
        inside = np.einsum("kij,kj->ki", self.edge_normals[hits], points)
        margin = (inside - self.edge_offsets[hits]).min(axis=1)
        best, best_t = -1, 2.0
        for k in range(len(hits)):
            if margin[k] >= -EDGE_TOLERANCE and t[k] < best_t and int(hits[k]) not in skip:
                best, best_t = int(hits[k]), float(t[k])
        return None if best < 0 else (best_t, best)
