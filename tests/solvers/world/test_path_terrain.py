"""The route (arc-length parametrised, bad routes refused) and the terrain samplers."""

import numpy as np
import pytest

from walker.solvers.errors import WalkerError
from walker.solvers.world.path import Path
from walker.solvers.world.terrain import MeshTerrain, Stairs, stairs_triangles


@pytest.mark.parametrize(
    "points, message",
    [
        (np.zeros((0, 3)), "no points"),
        (np.array([[1.0, 2.0, 0.0]]), "one point"),
        (np.array([[1.0, 2.0, 0.0], [1.0, 2.0, 0.5]]), "one point"),  # only z differs: no length
        (np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]), "too short"),
        (np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.5, 0.0, 0.0]]), "doubles back"),
    ],
)
def test_bad_routes_are_refused(points, message):
    with pytest.raises(WalkerError, match=message):
        Path(points)


def test_route_is_arc_length_parametrised_and_projected():
    a = np.linspace(0, np.pi, 400)
    p = Path(np.stack([np.cos(a), np.sin(a), 3 * a], 1))  # a helix: z is ignored
    assert p.length == pytest.approx(np.pi, rel=1e-4)
    assert np.allclose(p.point(p.length / 2), [0.0, 1.0], atol=1e-3)
    assert np.allclose(p.tangent(p.length / 2), [-1.0, 0.0], atol=1e-2)
    assert p.distance(np.array([[0.0, 0.5]]))[0] == pytest.approx(0.5, abs=1e-3)


def test_mesh_terrain_matches_analytic_stairs_exactly():
    mesh = MeshTerrain(stairs_triangles(rise=0.17, tread=0.28, steps=4, width=1.5))
    analytic = Stairs(0.17, 0.28, 4, width=1.5)
    rng = np.random.default_rng(3)
    q = np.stack([rng.uniform(-1.9, 5.9, 20000), rng.uniform(-0.74, 0.74, 20000)], 1)
    assert np.nanmax(np.abs(mesh.height(q) - analytic.height(q))) < 1e-9
    # the nosing stays sharp: 1 mm either side of a riser
    assert mesh.height(np.array([[0.279, 0.0], [0.281, 0.0]])).tolist() == pytest.approx([0.17, 0.34])
    assert np.isnan(mesh.height(np.array([[0.0, 5.0]])))[0]  # no ground off the mesh
    assert np.allclose(mesh.normal(np.array([[0.1, 0.0]])), [0, 0, 1])
    # overhead geometry (a lintel at 2.1 m over the floor) is not ground when asked for below it
    lintel = np.array([[(-1.5, -1, 2.1), (-0.5, -1, 2.1), (-0.5, 1, 2.1)]])
    roofed = MeshTerrain(np.concatenate([stairs_triangles(width=1.5), lintel]))
    q = np.array([[-0.8, 0.0]])
    assert roofed.height(q)[0] == pytest.approx(2.1)
    assert roofed.height(q, below=np.array([1.0]))[0] == pytest.approx(0.0)


def _quad(x0, x1, y0, y1, z):
    return [[(x0, y0, z), (x1, y0, z), (x1, y1, z)], [(x0, y0, z), (x1, y1, z), (x0, y1, z)]]


def test_mesh_ground_is_where_a_walker_can_stand():
    """A ceiling slab is not ground for a walker under it; a lone vertical plane is a wall as
    high as it is; a floor far larger than the bounds costs only the bounds."""
    from walker.solvers.world.terrain import MeshTerrain

    floor = _quad(-1e4, 1e4, -1e4, 1e4, 0.0)  # 20 km
    ceiling = _quad(-5, 10, -3, 3, 2.5) + _quad(-5, 10, -3, 3, 2.7)
    wall = [[(3, -3, 0), (3, 3, 0), (3, 3, 2.5)], [(3, -3, 0), (3, 3, 2.5), (3, -3, 2.5)]]
    bounds = ((-3.0, -3.0), (9.0, 3.0))
    mesh = MeshTerrain(np.array(floor + ceiling + wall), bounds=bounds, headroom=1.75, level=0.0)
    assert mesh.shape.prod() < 10_000  # the bounds' cells, not the floor's (10¹⁰ at 20 cm)
    z = mesh.height(np.array([[1.0, 0.0], [2.99, 0.5], [3.01, -0.5], [5.0, 0.0]]))
    assert z[0] == 0.0 and z[3] == 0.0  # under the ceiling: the floor
    assert np.all(z[1:3] >= 2.5)  # at the wall (it meets the ceiling): nothing lower to stand on
    plane = _quad(-5, 10, -3, 3, 2.5)  # a ceiling of one plane, the wall reaching up to it
    room = MeshTerrain(np.array(floor + plane + wall), bounds=bounds, headroom=1.75, level=0.0)
    assert np.all(room.height(np.array([[2.99, 0.0], [3.01, 0.0]])) >= 2.5)
    assert room.height(np.array([[1.0, 0.0]]))[0] == 0.0
    roof = MeshTerrain(np.array(floor + ceiling), bounds=bounds, headroom=1.75, level=3.0)
    assert roof.height(np.array([[1.0, 0.0]]))[0] == 2.7  # a route drawn on the roof walks it


def _closed_box(x0, x1, y0, y1, z0, z1):
    """The 12 triangles of a box, as a modeller makes a step or a crate: top, bottom and sides."""
    v = [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    faces = [(0, 2, 6, 4), (1, 5, 7, 3), (0, 4, 5, 1), (2, 3, 7, 6), (0, 1, 3, 2), (4, 6, 7, 5)]
    return [[v[a], v[b], v[c]] for a, b, c, _ in faces] + [[v[a], v[c], v[d]] for a, _, c, d in faces]


def test_level_cells_answer_as_testing_every_triangle():
    """Over cells and sub-cells whose points all have one height (floors, treads, the top of a
    box on a floor) a query takes that height without the full test; the heights are those of
    testing every candidate, bit for bit, at random points, grid and sub-cell corners and on
    edges, with a hole, a ramp, a box, closed boxes standing on the floor (bottoms on it, sides
    as walls) and a ceiling in the mesh, and with `below`."""
    hole = _quad(-2, 1, -1, 1, 0.0) + _quad(1.5, 3, -1, 1, 0.0)  # a 0.5 m gap at x 1..1.5
    ramp = [[(3, -1, 0), (5, -1, 0.3), (5, 1, 0.3)], [(3, -1, 0), (5, 1, 0.3), (3, 1, 0)]]
    box = _quad(0.2, 0.6, -0.2, 0.2, 0.15)
    ceiling = _quad(-2, 0, -1, 1, 2.4)
    steps = _closed_box(9.0, 9.31, -0.8, 0.8, 0.0, 0.17) + _closed_box(9.31, 9.62, -0.8, 0.8, 0.0, 0.9)
    floor = _quad(9.0, 11.0, -1, 1, 0.0)
    tris = np.array(
        stairs_triangles(start=(6.0, 0.0), width=2.0, floor=(5.0, 9.0)).tolist()
        + hole
        + ramp
        + box
        + ceiling
        + steps
        + floor
    )
    mesh = MeshTerrain(tris, headroom=1.75, level=0.0)

    def tested(q, lim):  # every candidate of the point's cell tested
        x, y = q[:, 0], q[:, 1]
        z = mesh._in_chunks(x, y, lim, mesh._cells(x, y), False)
        return np.where(np.isfinite(z), z, np.nan)

    rng = np.random.default_rng(7)
    q = np.concatenate(
        [
            np.stack([rng.uniform(-2.5, 11.5, 60000), rng.uniform(-1.2, 1.2, 60000)], 1),
            mesh.origin
            + mesh.cell / mesh.SUB * np.stack(np.meshgrid(np.arange(500), np.arange(100)), -1).reshape(-1, 2),
            np.stack([np.full(200, 1.0), np.linspace(-1, 1, 200)], 1),  # the hole's rim
            np.stack([np.linspace(-2, 11, 400), np.linspace(-1, 1, 400)], 1),  # across the diagonals
            np.stack([np.linspace(8.9, 9.8, 400), np.full(400, 0.8)], 1),  # along a box side
        ]
    )
    below = rng.uniform(-0.1, 2.0, len(q))
    for lim in (None, below):
        assert np.array_equal(mesh.height(q, lim), tested(q, lim), equal_nan=True)
    examined = mesh._known[:-1]
    assert examined.mean() > 0.5 and np.isfinite(mesh._cell_const[:-1][examined]).mean() > 0.5  # fast paths
    assert np.isfinite(mesh._sub_const).any()  # and so did the sub-cells of the others
    assert np.isnan(mesh.height(np.array([[1.25, 0.0]])))[0]  # the gap has no ground
