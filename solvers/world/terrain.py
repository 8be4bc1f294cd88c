"""Terrain height samplers (paper §4.2, "terrain status"): vectorised functions of ground position.

Every terrain offers `height(xy) -> z` for points (..., 2), NaN where there is no ground (the
planner fits its own sole planes to these heights). Analytic terrains (flat, ramp, stairs, box,
noise, and their union) serve the engine's tests; `MeshTerrain` answers exactly from world-space
triangles (and gives their normals) and is what the Blender adapter builds from the scene's meshes.
"""

from __future__ import annotations

import numpy as np

from ..errors import WalkerError


class Terrain:
    """Base: subclasses implement `height`."""

    def height(self, xy):
        raise NotImplementedError

    def height_at(self, x, y):
        """`height` of points given as their x and y components (arrays of one shape): the
        survey's form, which `MeshTerrain` answers without stacking them into (..., 2)."""
        return self.height(np.stack([x, y], -1))


class Flat(Terrain):
    def __init__(self, z: float = 0.0):
        self.z = z

    def height(self, xy):
        return np.full(np.shape(xy)[:-1], self.z, float)


def _along(xy, origin, direction):
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    rel = np.asarray(xy, float) - np.asarray(origin, float)
    return rel @ d, rel @ np.array([-d[1], d[0]])


class Ramp(Terrain):
    """Ground at `base`, rising at `angle_deg` from `start` along `direction` for `length` metres,
    then a plateau (or forever if length is None). Negative angles go down."""

    def __init__(self, angle_deg, start=(0.0, 0.0), direction=(1.0, 0.0), length=None, base=0.0):
        self.slope = np.tan(np.radians(angle_deg))
        self.start, self.direction, self.length, self.base = start, direction, length, base

    def height(self, xy):
        u, _ = _along(xy, self.start, self.direction)
        u = np.clip(u, 0.0, self.length if self.length is not None else np.inf)
        return self.base + self.slope * u


class Stairs(Terrain):
    """`steps` risers of `rise` (negative: down) every `tread` metres from `start` along
    `direction`, across a flight `width` wide (None: infinite). Exact step discontinuities."""

    def __init__(
        self, rise=0.17, tread=0.28, steps=6, start=(0.0, 0.0), direction=(1.0, 0.0), width=None, base=0.0
    ):
        self.rise, self.tread, self.steps = rise, tread, steps
        self.start, self.direction, self.width, self.base = start, direction, width, base

    def height(self, xy):
        u, v = _along(xy, self.start, self.direction)
        k = np.clip(np.floor(u / self.tread) + 1, 0, self.steps)
        z = self.base + self.rise * k
        if self.width is not None:
            z = np.where(np.abs(v) <= 0.5 * self.width, z, np.nan)
        return z


class Box(Terrain):
    """An axis-aligned block: top at `top`, footprint centre `center`, size (sx, sy); NaN
    outside so it combines with a ground through `Union`."""

    def __init__(self, center, size, top):
        self.center, self.size, self.top = np.asarray(center, float), np.asarray(size, float), top

    def height(self, xy):
        rel = np.abs(np.asarray(xy, float) - self.center)
        inside = np.all(rel <= 0.5 * self.size, axis=-1)
        return np.where(inside, self.top, np.nan)


class Noise(Terrain):
    """Smooth rolling ground: a sum of a few sinusoids, `amplitude` metres, `wavelength` metres."""

    def __init__(self, amplitude=0.03, wavelength=1.5, seed=0, base=0.0):
        rng = np.random.default_rng(seed)
        self.k = rng.normal(size=(4, 2))
        self.k *= 2 * np.pi / wavelength / np.linalg.norm(self.k, axis=1, keepdims=True)
        self.phase = rng.uniform(0, 2 * np.pi, 4)
        self.amplitude, self.base = amplitude, base

    def height(self, xy):
        xy = np.asarray(xy, float)
        return self.base + 0.5 * self.amplitude * np.sin(xy @ self.k.T + self.phase).sum(-1) / 2


class Union(Terrain):
    """The highest surface of several terrains (NaN parts ignored)."""

    def __init__(self, *parts):
        self.parts = parts

    def height(self, xy):
        return np.fmax.reduce(np.stack([p.height(xy) for p in self.parts]), axis=0)  # NaN: no part


class MeshTerrain(Terrain):
    """Exact heights of the ground a walker stands on, from world-space triangles (M, 3, 3).

    Ground is an upward-facing triangle (either winding); vertical ones become wall strips
    (`_wall_strips`). With a `headroom` (the walker's standing height), a surface is ground only
    where nothing of the mesh lies in that height above it, and of several such storeys over a
    point (a floor under a ceiling or a bridge deck) the one nearest `level` (the route's
    height; None: the highest) is taken; without one, the highest surface. Triangles are
    bucketed once into a uniform XY grid over `bounds` ((lo_xy, hi_xy), default their extent:
    a floor far larger than the route costs only the route's area); a height is the one height
    of its cell or sub-cell where the triangles there give every point one, else found by
    testing the triangles touching its sub-cell, batched in numpy. No interpolation, so stair nosings and box
    rims stay sharp. `below` (optional, per query) ignores surfaces higher than it.
    """

    CHUNK = 16384  # query points tested per pass (_tested): its per-candidate arrays stay a few MiB
    MAX_CELLS = 1_000_000  # the grid coarsens rather than grow past this
    FINE, FINE_CELLS = 0.1, 100_000  # m, cells: see __init__
    SUB = 4  # a cell whose points do not all have one height is divided SUB x SUB (_examine)
    ROWS = 1 << 18  # (cell, candidate, sub-cell) rows examined at once
    BLOCK = 1 << 15  # query points answered at once: their temporaries (a few tens of them,
    # 256 KiB each) stay in cache and are re-used, where a survey's hundreds of thousands of
    # points at once would have the allocator map fresh pages for every one

    def __init__(
        self,
        triangles,
        cell: float | None = None,
        min_normal_z: float = 0.05,
        bounds=None,
        headroom: float = 0.0,
        level: float | None = None,
    ):
        tri = np.asarray(triangles, float).reshape(-1, 3, 3)
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        n = np.cross(e1, e2)
        area2 = np.linalg.norm(n, axis=1)
        ok = area2 > 1e-12
        n[ok] /= area2[ok, None]
        upward = ok & (np.abs(n[:, 2]) > min_normal_z)
        low = 0.25 * headroom if headroom > 0 else np.inf  # a step's face, not a wall (about max rise)
        walls = _wall_strips(tri[ok & ~upward], tri[upward], bounds, low)
        depth = np.concatenate([np.zeros(upward.sum()), walls[1]])
        tri = np.concatenate([tri[upward], walls[0]])
        n = np.concatenate([n[upward], np.tile([0.0, 0.0, 1.0], (len(walls[0]), 1))])
        self.headroom, self.level = float(headroom), level
        lo, hi = tri[:, :, :2].min(axis=1), tri[:, :, :2].max(axis=1)
        if bounds is not None:
            b_lo, b_hi = (np.asarray(b, float) for b in bounds)
            keep = np.all(hi >= b_lo, axis=1) & np.all(lo <= b_hi, axis=1)
            tri, n, depth = tri[keep], n[keep], depth[keep]
            lo, hi = np.maximum(lo[keep], b_lo), np.minimum(hi[keep], b_hi)
        if len(tri) == 0:
            raise WalkerError("the terrain has no walkable (upward-facing) surface")
        n = np.where(n[:, 2:3] < 0, -n, n)  # orientation of the winding does not matter
        self.triangles, self.normals = tri, n
        self.origin = lo.min(axis=0) - 1e-6
        extent = hi.max(axis=0) + 1e-6 - self.origin
        if cell is None:  # about four triangles' worth of area per cell, within sane bounds,
            # and no coarser than FINE while that stays within FINE_CELLS: most cells of a floor
            # or a tread are then of one height (_constants)
            cell = float(np.clip(np.sqrt(np.prod(extent) / len(tri)) * 0.7, 0.02, 0.25))
            cell = min(cell, max(self.FINE, float(np.sqrt(np.prod(extent) / self.FINE_CELLS))))
        self.cell = max(cell, float(np.sqrt(np.prod(extent) / self.MAX_CELLS)))
        self.shape = np.maximum(np.ceil(extent / self.cell).astype(int), 1)
        self._edges = _edge_planes(tri[:, :, :2])
        self._bucket(lo, hi)
        self._rows = _barycentric_rows(tri)
        self._depth = depth
        self._one_heights()

    def _one_heights(self):
        """The tables of `_constants`, and the cells' and sub-cells' heights, empty: each cell
        is examined when a query first reaches it (`_examine`)."""
        corners_z = self.triangles[:, :, 2]
        self._flat = np.all(corners_z == corners_z[:, :1], axis=1)
        xy = self.triangles[:, :, :2]
        t_lo, t_hi = xy.min(axis=1), xy.max(axis=1)
        margin = 1e-6 + 2e-9 * (t_hi - t_lo).max(axis=1)  # past a hit's tolerance on any triangle
        normals, offsets = self._edges
        self._planes = (
            t_lo.T.copy(),
            t_hi.T.copy(),
            margin,
            normals.transpose(1, 2, 0).copy(),
            offsets.T.copy(),
        )
        n_cells = len(self._cell_start) - 1
        # a cell's one height (-inf: none), NaN where its points may differ, +inf until it is
        # examined (no height is infinite)
        self._cell_const = np.full(n_cells + 1, np.inf)
        self._cell_const[-1] = -np.inf  # past the last cell: nothing
        self._sub_block = np.full(n_cells + 1, -1)  # cell -> its row of _sub_const, -1: undivided
        self._sub_const = np.empty((0, self.SUB * self.SUB))
        self._sub_tris = np.empty(0, np.int64)  # the candidates that touch each sub-cell
        self._sub_begin, self._sub_count = np.empty(0, np.int64), np.empty(0, np.int64)  # of one

    @property
    def _known(self):
        """(cells + 1,) bool: which cells a query has reached (and so examined)."""
        return self._cell_const != np.inf

    def _bucket(self, lo, hi):
        """Candidate lists: the triangles that touch each grid cell (those whose bounding box
        does, less those a separating edge keeps out of it)."""
        i0 = np.floor((lo - self.origin) / self.cell).astype(int)
        i1 = np.minimum(np.floor((hi - self.origin) / self.cell).astype(int), self.shape - 1)
        nx, ny = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
        counts = nx * ny
        tri_id = np.repeat(np.arange(len(lo)), counts)
        local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        cx, cy = np.divmod(local, ny.take(tri_id))  # y fastest: each triangle's cells in order
        keep = _touches(self._edges, tri_id, cx, cy, i0, nx, ny, self.origin, self.cell)
        keep |= (counts == 1).take(tri_id)  # a triangle within one cell touches it
        cx += i0[:, 0].take(tri_id)
        cy += i0[:, 1].take(tri_id)
        cell_id = cx
        cell_id *= self.shape[1]
        cell_id += cy
        tri_id, cell_id = tri_id[keep], cell_id[keep]
        order = np.argsort(cell_id, kind="stable")  # by cell, then triangle
        self._cell_tris = tri_id.take(order)
        n_cells = self.shape[0] * self.shape[1]
        self._cell_start = np.concatenate([[0], np.cumsum(np.bincount(cell_id, minlength=n_cells))])

    def _constants(self, cells, sub):
        """(len(cells), sub * sub) the one height (-inf: none) every point of each cell's
        sub-cells has, or NaN where points may differ. A sub-cell has one height where each
        candidate touching it is level and either covers it whole (its corners strictly
        within: no tolerance) or stands at the height and depth of one that does: every point
        then hits those same heights, so its height is that of the sub-cell's centre (tested
        as any point is), or of its one candidate. A sub-cell no candidate touches has none.
        Also the candidates touching each sub-cell without one height, as (sub-cell, triangle)
        rows. Computed on the (candidate pair, sub-cell) rows, a pair a row of (P, k) arrays
        (flattened where rows are counted: pair-major)."""
        n, k = len(cells), sub * sub
        owner, tri = self._pairs(cells)
        z = self.triangles[tri, 0, 2]
        twin_of = _groups(owner, z, self._depth.take(tri))  # the same cell, height and depth
        ix, iy = np.divmod(cells, self.shape[1])
        gx, gy = self._lattice(0, ix, sub), self._lattice(1, iy, sub)  # (n, sub + 1) edges
        px, py = gx.take(owner, axis=0), gy.take(owner, axis=0)  # (P, sub + 1): each pair's cell's
        inside = self._corners_inside(tri, px, py)  # (P, sub + 1, sub + 1)
        s = np.arange(k)  # the sub-cells, s = a * sub + b
        a, b = s // sub, s % sub
        touch = self._touching(tri[:, None], px[:, a], px[:, a + 1], py[:, b], py[:, b + 1])  # (P, k)
        cover = touch & inside[:, a, b] & inside[:, a + 1, b]  # its four corners within
        cover &= inside[:, a, b + 1] & inside[:, a + 1, b + 1]
        group = (owner[:, None] * k + s).reshape(-1)  # (cell, sub-cell) of each row
        twin_group = (twin_of[:, None] * k + s).reshape(-1)
        touch, cover = touch.reshape(-1), cover.reshape(-1)
        twin = np.bincount(twin_group, cover, (twin_of.max(initial=0) + 1) * k).take(twin_group) > 0
        level = np.repeat(self._flat.take(tri), k)
        bad = np.bincount(group, touch & ~(level & (cover | twin)), n * k) > 0
        one = ~bad & (np.bincount(group, cover, n * k) > 0)
        touching = np.bincount(group, touch, n * k)
        out = np.where(touching > 0, np.nan, -np.inf)
        alone = one & (touching == 1)
        out[alone] = np.bincount(group, touch * np.repeat(z, k), n * k)[alone]
        many = np.nonzero(one & (touching > 1))[0]
        if len(many):
            c, a, b = many // k, many % k // sub, many % sub
            cx, cy = 0.5 * (gx[c, a] + gx[c, a + 1]), 0.5 * (gy[c, b] + gy[c, b + 1])
            out[many] = self._in_chunks(cx, cy, None, cells.take(c), False)  # at their centres
        keep = touch & np.isnan(out).take(group)
        return out.reshape(n, k), group[keep], np.repeat(tri, k)[keep]

    def _pairs(self, cells):
        """(cell's row in `cells`, candidate triangle) of every candidate of `cells`."""
        start = self._cell_start.take(cells)
        counts = self._cell_start.take(cells + 1) - start
        owner = np.repeat(np.arange(len(cells)), counts)
        first = np.cumsum(counts) - counts
        return owner, self._cell_tris.take(np.arange(len(owner)) - np.repeat(first - start, counts))

    def _lattice(self, axis, i, sub):
        """(len(i), sub + 1) coordinates on `axis` of the sub-cell edges of cell indices `i`."""
        return self.origin[axis] + self.cell * (i[:, None] + np.arange(sub + 1) / sub)

    def _corners_inside(self, tri, gx, gy):
        """(P, sub + 1, sub + 1) whether each sub-cell corner of the pair's cell (its lattice
        lines `gx`, `gy`, (P, sub + 1)) lies strictly within the pair's triangle (no
        tolerance): a sub-cell whose four corners do lies wholly within it (a triangle is
        convex)."""
        r = self._rows.take(tri, axis=1)[:, :, None, None]  # (9, P, 1, 1)
        px, py = gx[:, :, None] - r[0], gy[:, None, :] - r[1]  # (P, sub + 1, 1), (P, 1, sub + 1)
        u, v = px * r[2] + py * r[3], px * r[4] + py * r[5]
        return (u >= 0) & (v >= 0) & (u + v <= 1)

    def _touching(self, tri, x_lo, x_hi, y_lo, y_hi):
        """(P,) whether each candidate triangle may touch its box [x_lo, x_hi] x [y_lo, y_hi]
        grown by a margin past the reach of a hit's tolerance: their bounding boxes overlap
        and no edge of the triangle has the whole box outside (as _touches)."""
        t_lo, t_hi, margin, normals, offsets = (v.take(tri, axis=-1) for v in self._planes)
        x_lo, x_hi, y_lo, y_hi = x_lo - margin, x_hi + margin, y_lo - margin, y_hi + margin
        ok = (t_hi[0] >= x_lo) & (t_lo[0] <= x_hi) & (t_hi[1] >= y_lo) & (t_lo[1] <= y_hi)
        for e in range(3):
            nx, ny = normals[e, 0], normals[e, 1]
            ok &= np.maximum(nx * x_lo, nx * x_hi) + np.maximum(ny * y_lo, ny * y_hi) >= offsets[e]
        return ok

    def _query(self, x, y, below=None, winner=False):
        """Highest standable hit z (or -inf) per query point (x, y components, one shape) below
        `below`, every candidate of its cell tested (`_tested`); with `winner`, (z, its
        triangle or -1). Heights without a bound come from height_at (the one heights)."""
        shape = np.shape(x)
        x, y = np.asarray(x, float).reshape(-1), np.asarray(y, float).reshape(-1)
        lim = None if below is None else np.broadcast_to(np.asarray(below, float), shape).reshape(-1)
        return self._in_chunks(x, y, lim, self._cells(x, y), winner)

    def _lookup(self, cid, out=None):
        """(the one heights of cells `cid` as they are now, +inf where a cell is not examined
        yet; the points whose cell has no one height, or is not examined)."""
        best = self._cell_const.take(cid, out=out, mode="clip")  # every cid is a cell
        some = best < np.inf
        return best, np.nonzero(np.logical_not(some, out=some))[0]

    @staticmethod
    def _unreached(cid, best, some):
        """The cells (with repeats) of the points `some` that `_lookup` found not examined."""
        return cid.take(some)[best.take(some) == np.inf]

    def _reach(self, cells):
        """Examine the cells of the arrays `cells` (with repeats), all at once."""
        cells = [c for c in cells if len(c)]
        if cells:
            reached = np.zeros(len(self._cell_const), bool)
            for c in cells:
                reached[c] = True  # the cells, without sorting the points
            self._examine(np.nonzero(reached)[0])

    def _examined_heights(self, x, y, cid, best, some):
        """_query's heights, in `best` (`_lookup`'s, with its points `some`), of points whose
        cells `cid` are all examined now."""
        if len(some):
            late = some[best.take(some) == np.inf]  # examined since the lookup
            if len(late):
                best[late] = self._cell_const.take(cid.take(late))
            some = some[np.isnan(best.take(some))]
        if len(some):
            best[some], sub = self._sub_heights(x.take(some), y.take(some), cid.take(some))
            tested = np.isnan(best.take(some))
            other, sub = some[tested], sub[tested]
            if len(other):  # tested on the candidates that touch their sub-cells
                lists = (self._sub_begin.take(sub), self._sub_count.take(sub))
                best[other] = self._in_chunks(x.take(other), y.take(other), None, None, False, lists)
        return best

    def _in_chunks(self, x, y, lim, cid, winner, lists=None):
        """`_tested`, CHUNK points at a time."""
        if len(x) <= self.CHUNK:
            return self._tested(x, y, lim, cid, winner, lists)
        pieces = [slice(i, i + self.CHUNK) for i in range(0, len(x), self.CHUNK)]
        parts = [
            self._tested(
                x[p],
                y[p],
                None if lim is None else lim[p],
                None if cid is None else cid[p],
                winner,
                None if lists is None else (lists[0][p], lists[1][p]),
            )
            for p in pieces
        ]
        if not winner:
            return np.concatenate(parts)
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def _examine(self, cells):
        """The one heights of `cells`, and of the SUB x SUB sub-cells of those without one,
        made once: only for cells the queries reach; sub-cells about ROWS (cell, candidate,
        sub-cell) rows at a time, so a dense mesh's examination stays a few tens of MiB."""
        one = self._constants(cells, 1)[0][:, 0]
        self._cell_const[cells] = one
        split = cells[np.isnan(one)]
        if len(split):
            rows = np.cumsum(np.diff(self._cell_start).take(split)) * (self.SUB * self.SUB)
            for part in np.split(split, np.searchsorted(rows, np.arange(self.ROWS, rows[-1], self.ROWS))):
                self._divide(part)

    def _divide(self, cells):
        """The sub-cells of `cells`: their one heights, and the candidates touching those
        without one."""
        self._sub_block[cells] = len(self._sub_const) + np.arange(len(cells))
        heights, group, tris = self._constants(cells, self.SUB)
        self._sub_const = np.concatenate([self._sub_const, heights])
        counts = np.bincount(group, minlength=heights.size)
        begin = len(self._sub_tris) + np.cumsum(counts) - counts
        self._sub_begin = np.concatenate([self._sub_begin, begin])
        self._sub_count = np.concatenate([self._sub_count, counts])
        self._sub_tris = np.concatenate([self._sub_tris, tris[np.argsort(group, kind="stable")]])

    def _sub_heights(self, x, y, cid):
        """(the one height of each point's sub-cell or NaN, the sub-cell's number) of points
        (x, y) in examined cells `cid` without one height."""
        fx, fy = self._place(x, y)
        k = self.SUB  # a power of two: k f is exact, and trunc(k f) = k trunc(f) + the sub-cell
        sub = self._sub_block.take(cid)
        sub *= k * k
        sx = (fx * k).astype(np.int64)
        sx &= k - 1
        sx *= k
        sub += sx
        sy = (fy * k).astype(np.int64)
        sy &= k - 1
        sub += sy
        return self._sub_const.reshape(-1).take(sub), sub

    def _place(self, x, y):
        """The points' place in cells along x and y."""
        fx = x - self.origin[0]  # as _bucket divides
        fx /= self.cell
        fy = y - self.origin[1]
        fy /= self.cell
        return fx, fy

    def _cells(self, x, y):
        """Grid cell of each point (points off the grid get the empty cell past the last)."""
        fx, fy = self._place(x, y)
        ix, iy = fx.astype(np.int64), fy.astype(np.int64)  # truncated: a point before the grid
        n_x, n_y = self.shape
        # is caught by f >= 0; past it, i < n is f < n. Points all on the grid (the usual
        # case) are seen from the extremes, without a mask
        on_grid = len(fx) == 0 or bool(fx.min() >= 0 and fy.min() >= 0 and fx.max() < n_x and fy.max() < n_y)
        outside = None if on_grid else ~((fx >= 0) & (fy >= 0) & (ix < n_x) & (iy < n_y))
        ix *= n_y
        ix += iy
        if outside is not None:
            ix[outside] = len(self._cell_start) - 1  # past the last cell: no candidates
        return ix

    def _tested(self, x, y, lim, cid, winner, lists=None):
        """The height (and with `winner` the triangle) of each point, testing every candidate
        of its cell `cid`, or of its sub-cell: `lists`, each point's (start, count) in
        _sub_tris (every triangle that can hold a point of the sub-cell is there)."""
        if lists is None:
            start, source = self._cell_start.take(cid), self._cell_tris
            counts = self._cell_start.take(cid + 1, mode="clip") - start
        else:
            (start, counts), source = lists, self._sub_tris
        first = np.cumsum(counts) - counts
        point = np.repeat(np.arange(len(x)), counts)
        k = np.arange(len(point)) - first.take(point)
        t = source.take(start.take(point) + k)
        below = None if lim is None else lim.take(point)
        z, hit = _hits(self._rows.take(t, axis=1), x.take(point), y.take(point), below)
        if self.headroom > 0:
            hit = self._standable(z, hit, point, counts, self._depth.take(t))
            z = np.where(hit, z, -np.inf)
        best_z = np.full(len(x), -np.inf)
        has = counts > 0  # candidates are grouped by point, in order: reduce each group
        if has.any():
            best_z[has] = np.maximum.reduceat(z, first[has])
        if not winner:  # heights only: the winning triangle is for normals
            return best_z
        best = np.full(len(x), -1)
        is_best = hit & (z == best_z.take(point))
        best[point[is_best]] = t[is_best]
        return best_z, best

    def _standable(self, z, hit, point, counts, depth):
        """The hits a walker can stand on: nothing of the mesh (a surface, or a wall's span
        from its foot to its top) in the `headroom` above it. Where several such storeys lie
        over one point (a floor under a ceiling or a bridge deck), the one nearest `level`
        (the route's height), or else the highest."""
        hits = np.bincount(point[hit], minlength=len(counts))
        rows = np.nonzero(hit & (hits.take(point) > 1))[0]  # of points hit more than once,
        if len(rows) == 0:  # grouped by point: one row per storey in a (point, storey) table
            return hit
        owner = point.take(rows)
        new = np.ones(len(rows), bool)
        new[1:] = owner[1:] != owner[:-1]
        group = np.cumsum(new) - 1
        first = np.nonzero(new)[0]
        col = np.arange(len(rows)) - first.take(group)
        shape = (len(first), int(col.max()) + 1)
        real = np.zeros(shape, bool)
        real[group, col] = True
        top, foot = np.full(shape, -np.inf), np.full(shape, np.inf)
        top[group, col] = z.take(rows)
        foot[group, col] = z.take(rows) - depth.take(rows)
        over = top[:, None, :] > top[:, :, None] + 1e-6  # [point, storey, other]: above it
        above = over & (foot[:, None, :] < top[:, :, None] + self.headroom)
        free = real & ~above.any(axis=2)
        if self.level is None:
            rank = np.where(free, top, -np.inf)
        else:
            rank = np.where(free, -np.abs(top - self.level), -np.inf)
        chosen = free & (rank == rank.max(axis=1, keepdims=True))
        chosen &= top == np.where(chosen, top, -np.inf).max(axis=1, keepdims=True)
        out = hit.copy()
        out[rows] = chosen[group, col]
        return out

    def height(self, xy, below=None):
        xy = np.asarray(xy, float)
        return self.height_at(xy[..., 0], xy[..., 1], below)

    def height_at(self, x, y, below=None):
        """`height` of points given as their x and y components: the one height of the point's
        cell or sub-cell where it has one (`_constants`), else the sub-cell's candidates tested.
        BLOCK points at a time, in two passes: their cells, and every cell not examined yet
        examined at once; then their heights (each point's height is its own, however they are
        grouped)."""
        shape = np.shape(x)
        if below is not None:
            z = self._query(x, y, below)  # a new array: -inf where there is no ground
        else:
            x, y = np.asarray(x, float).reshape(-1), np.asarray(y, float).reshape(-1)
            blocks = [slice(i, i + self.BLOCK) for i in range(0, len(x), self.BLOCK)]
            cid, z, some = np.empty(len(x), np.int64), np.empty(len(x)), []
            for b in blocks:
                cid[b] = self._cells(x[b], y[b])
                some.append(self._lookup(cid[b], out=z[b])[1])
            self._reach([self._unreached(cid[b], z[b], p) for b, p in zip(blocks, some)])
            for b, p in zip(blocks, some):
                self._examined_heights(x[b], y[b], cid[b], z[b], p)  # in place
        np.copyto(z, np.nan, where=z == -np.inf)
        return z.reshape(shape)

    def normal(self, xy, below=None):
        """Unit normal (..., 3) of the triangle `height` finds, NaN where there is none."""
        xy = np.asarray(xy, float)
        _, winner = self._query(xy[..., 0], xy[..., 1], below, winner=True)
        n = np.where((winner >= 0)[:, None], self.normals[np.maximum(winner, 0)], np.nan)
        return n.reshape(np.shape(xy)[:-1] + (3,))


def _groups(*keys):
    """(N,) a group number per row, the same where every key (arrays of N) is."""
    order = np.lexsort(keys[::-1])
    new = np.zeros(len(order), bool)
    new[:1] = True
    for key in keys:
        ordered = key.take(order)
        new[1:] |= ordered[1:] != ordered[:-1]
    groups = np.empty(len(order), np.int64)
    groups[order] = np.cumsum(new) - 1
    return groups


def _edge_planes(tri_xy):
    """(T, 3, 2) inward normals and (T, 3) offsets of each triangle's edges: a point p is on
    the triangle's side of edge i where normal_i · p >= offset_i."""
    a = tri_xy
    b = np.roll(tri_xy, -1, axis=1)
    c = np.roll(tri_xy, -2, axis=1)
    n = np.stack([a[..., 1] - b[..., 1], b[..., 0] - a[..., 0]], -1)
    inner = np.where(np.sum(n * (c - a), -1) < 0, -1.0, 1.0)
    n = n * inner[..., None]
    return n, np.sum(n * a, -1)


def _touches(edges, tri, qx, qy, i0, nx, ny, origin, cell, margin=1e-6):
    """(P,) whether each triangle `tri` (of `edges`, their `_edge_planes`) may touch its
    square grid cell, the (qx, qy)-th of the triangle's bounding box of nx by ny cells from
    cell i0 (T, 2): [corner, corner + cell]² grown by `margin`, the corner at origin + cell
    (cx, cy): no edge of it has the whole cell outside. The bounding boxes already overlap,
    so the axes' test is done. An edge's reach into a cell is a sum of its reach along x,
    which depends on the cell's column only, and along y (its row): each is made once per
    triangle and column (row), then added per cell. Written per edge and axis: arithmetic
    over a last axis of 2 or 3 is numpy's slow case."""
    normals, offsets = edges
    lines = []  # per axis: each line's triangle, its coordinates from .. to, and the first's index
    for axis, n in ((0, nx), (1, ny)):
        owner = np.repeat(np.arange(len(n)), n)
        first = np.cumsum(n) - n
        at = origin[axis] + cell * (np.arange(len(owner)) - first.take(owner) + i0[:, axis].take(owner))
        lines.append((owner, at - margin, at + cell + margin, first))
    (col_tri, x_lo, x_hi, col_first), (row_tri, y_lo, y_hi, row_first) = lines
    col, row = col_first.take(tri) + qx, row_first.take(tri) + qy
    ok = np.ones(len(tri), bool)
    for e in range(3):
        a, b = normals[:, e, 0].take(col_tri), normals[:, e, 1].take(row_tri)
        along_x, along_y = np.maximum(a * x_lo, a * x_hi), np.maximum(b * y_lo, b * y_hi)
        ok &= along_x.take(col) + along_y.take(row) >= offsets[:, e].take(tri)  # the furthest corner inward
    return ok


WALL = 0.025  # m: half the thickness a free-standing vertical face is given (soles are sampled every 4 cm)


def _wall_strips(tri, surfaces, bounds, low):
    """Vertical triangles (a wall, even a single plane, a fence) as what a foot meets: each a
    strip 2 WALL thick along its ground line, topped at its highest corner, with the depth from
    that top down to its lowest corner. A face no taller than `low` whose top meets an upward
    surface beside it (a riser under its tread, the side of a curb) is left out: that surface
    already stands in its place, and a strip would lend it a false rim. ((2W, 3, 3) triangles,
    (2W,) depths)."""
    none = np.empty((0, 3, 3)), np.empty(0)
    if len(tri) == 0 or len(surfaces) == 0:
        return none
    xy = tri[:, :, :2]
    gap = np.linalg.norm(xy[:, [0, 1, 2]] - xy[:, [1, 2, 0]], axis=-1)  # edges ab, bc, ca
    k = np.argmax(gap, axis=1)
    a, b = xy[np.arange(len(tri)), k], xy[np.arange(len(tri)), (k + 1) % 3]
    length = gap[np.arange(len(tri)), k]
    keep = length > 1e-9
    a, b, length, tri = a[keep], b[keep], length[keep], tri[keep]
    side = np.stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]], -1) / length[:, None] * WALL
    top, foot = tri[:, :, 2].max(axis=1), tri[:, :, 2].min(axis=1)
    ground = MeshTerrain(surfaces, bounds=bounds)
    mid = 0.5 * (a + b)
    beside = ground.height(np.stack([mid - 2 * side, mid + 2 * side], 1))
    alone = ~np.any(np.abs(beside - top[:, None]) <= 0.01, axis=1)  # NaN: no surface there
    alone |= top - foot > low
    a, b, side, top, foot = a[alone], b[alone], side[alone], top[alone], foot[alone]
    if len(a) == 0:
        return none
    corners = np.stack([a - side, b - side, b + side, a + side], 1)
    corners = np.concatenate([corners, np.broadcast_to(top[:, None, None], (len(top), 4, 1))], -1)
    strips = np.concatenate([corners[:, [0, 1, 2]], corners[:, [0, 2, 3]]])
    return strips, np.concatenate([top - foot, top - foot])


def _barycentric_rows(tri):
    """(9, T): per triangle one column (corner a, the rows turning (p - a) into (u, v), z at a
    and its rises along both edges), stored row by row so a gather of candidates gives each
    component contiguous. The caller keeps |normal z| away from zero, so the projected
    determinant is too."""
    a = tri[:, 0, :2]
    v0, v1 = tri[:, 1, :2] - a, tri[:, 2, :2] - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    z = tri[:, :, 2]
    rows = np.column_stack(
        [
            a,
            v1[:, 1] / det,
            -v1[:, 0] / det,
            -v0[:, 1] / det,
            v0[:, 0] / det,
            z[:, 0],
            z[:, 1] - z[:, 0],
            z[:, 2] - z[:, 0],
        ]
    )
    return np.ascontiguousarray(rows.T)


def _hits(r, x, y, lim):
    """(z or -inf, hit) of points (x, y) against candidate columns r (9, ...) of
    `_barycentric_rows`, broadcast together; `lim` (broadcast) drops hits above it."""
    px, py = x - r[0], y - r[1]
    u = px * r[2] + py * r[3]
    v = px * r[4] + py * r[5]
    eps = 1e-9
    hit = (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)
    z = r[6] + u * r[7] + v * r[8]
    if lim is not None:
        hit &= z <= lim + 1e-6
    return np.where(hit, z, -np.inf), hit


def stairs_triangles(rise=0.17, tread=0.28, steps=4, start=(0.0, 0.0), width=1.5, floor=(-2.0, 6.0)):
    """Triangles of a floor and a flight of stairs along +X: a mesh for testing `MeshTerrain`
    against the analytic `Stairs`."""
    x0, y0 = start
    tris = []

    def quad(xa, xb, z):
        ya, yb = y0 - width / 2, y0 + width / 2
        tris.extend([[(xa, ya, z), (xb, ya, z), (xb, yb, z)], [(xa, ya, z), (xb, yb, z), (xa, yb, z)]])

    quad(floor[0], x0, 0.0)
    for k in range(steps):
        quad(x0 + k * tread, x0 + (k + 1) * tread, rise * (k + 1))
    quad(x0 + steps * tread, floor[1], rise * steps)
    return np.array(tris)
