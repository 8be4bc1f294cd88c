"""The ground: meshes (modifiers applied) -> the engine's MeshTerrain over the route's corridor
(paper §4.2, "terrain status"). Without a terrain collection, every visible mesh that is not part
of the character and not the route is ground."""

from __future__ import annotations

import hashlib

import numpy as np

from ...solvers.errors import WalkerError
from ...solvers.world.terrain import MeshTerrain

CORRIDOR = 3.0  # m of terrain kept on either side of the route


def terrain_objects(scene, view_layer, armature, route, collection=None):
    """Mesh objects to walk on: the collection's, else every visible mesh but a character's
    (any armature's children and the meshes armatures deform: another character's body moves
    and is not ground); never a part of the walking character nor the route."""
    if collection is not None:
        objs = [o for o in collection.all_objects if o.type == "MESH" and not belongs_to(o, armature)]
        if not objs:
            raise WalkerError(f"the terrain collection '{collection.name}' has no meshes")
        return objs
    out = []
    for o in scene.objects:
        if o.type != "MESH" or not o.visible_get(view_layer=view_layer) or o is route:
            continue
        if belongs_to(o, None):  # any character, the walking one too
            continue
        out.append(o)
    return out


def belongs_to(obj, armature):
    """Whether `obj` is part of the character: parented under `armature` or deformed by it
    (`armature` None: by any armature)."""

    def one_of(other):
        return other is not None and (other == armature if armature is not None else other.type == "ARMATURE")

    parent = obj.parent
    while parent is not None:
        if one_of(parent):
            return True
        parent = parent.parent
    return any(m.type == "ARMATURE" and one_of(m.object) for m in obj.modifiers)


def read_meshes(objs, depsgraph) -> list:
    """Each mesh evaluated once (modifiers applied): [(object name, world matrix (4, 4),
    local vertices (V, 3), triangle vertex indices (T, 3))], the one read that both the
    fingerprint and the terrain are made from."""
    out = []
    for obj in objs:
        ev = obj.evaluated_get(depsgraph)
        mesh = ev.to_mesh()
        try:
            mesh.calc_loop_triangles()
            co = np.empty(len(mesh.vertices) * 3, np.float32)  # Blender's own type: a copy
            mesh.vertices.foreach_get("co", co)
            idx = np.empty(len(mesh.loop_triangles) * 3, np.int32)
            mesh.loop_triangles.foreach_get("vertices", idx)
        finally:
            ev.to_mesh_clear()
        co = co.reshape(-1, 3).astype(np.float64)
        bad = np.nonzero(~np.isfinite(co).all(axis=1))[0]
        if len(bad):
            raise WalkerError(
                f"the terrain mesh '{obj.name}' has {len(bad)} vertex(es) without a position "
                f"(NaN or infinite coordinates, the first is vertex {bad[0]}): fix or delete them"
            )
        out.append((obj.name, np.array(ev.matrix_world), co, idx.reshape(-1, 3)))
    return out


def terrain_triangles(meshes, route_xy=None) -> np.ndarray:
    """World-space triangles (M, 3, 3) of `read_meshes`; if `route_xy` is given, only triangles
    within CORRIDOR metres of the route's bounding box."""
    tris = [co[idx] @ m[:3, :3].T + m[:3, 3] for _, m, co, idx in meshes if len(idx)]
    if not tris:
        raise WalkerError("there is no terrain: add a floor mesh (or choose a terrain collection)")
    tris = np.concatenate(tris)
    if route_xy is not None:
        lo, hi = route_xy.min(axis=0) - CORRIDOR, route_xy.max(axis=0) + CORRIDOR
        txy = tris[:, :, :2]
        keep = np.all(txy.max(axis=1) >= lo, axis=1) & np.all(txy.min(axis=1) <= hi, axis=1)
        tris = tris[keep]
        if len(tris) == 0:
            raise WalkerError("there is no terrain under the route")
    return tris


def fingerprint(meshes) -> tuple:
    """A summary of `read_meshes` that changes when the terrain does: names, transforms and a
    hash of every vertex and triangle."""
    parts = []
    for name, m, co, idx in meshes:
        digest = hashlib.blake2b(co.tobytes(), digest_size=16)
        digest.update(idx.tobytes())
        parts.append((name, np.round(m, 6).tobytes(), digest.hexdigest()))
    return tuple(parts)


def build_terrain(meshes, route_xy, headroom: float = 0.0, level: float | None = None) -> MeshTerrain:
    """The MeshTerrain of `read_meshes` over the route's corridor: its grid covers the corridor
    only, however far the floor mesh reaches. Ground is where a walker `headroom` tall can
    stand; of storeys over one another (a floor under a ceiling or a bridge), the one nearest
    the route's height `level`."""
    bounds = (route_xy.min(axis=0) - CORRIDOR, route_xy.max(axis=0) + CORRIDOR)
    tris = terrain_triangles(meshes, route_xy)
    return MeshTerrain(tris, bounds=bounds, headroom=headroom, level=level)
