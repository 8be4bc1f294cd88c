"""Vectorised rotations and rigid transforms (numpy only; every function takes leading batch axes).

Body orientation convention: the travel frame has forward +x, left +y, up +z. A rig's rest space
faces -Y with its left at +X, so `body_rotation(yaw, pitch, roll)` maps rest space to a body that
faces heading `yaw` (radians, counter-clockwise from +X), with its forward axis pitched up by
`pitch` and its left side raised by `roll`.
"""

from __future__ import annotations

import numpy as np

REST_TO_TRAVEL = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # Rz(+90°)


def _about_axis(a, i, j):
    """Rotations by angles `a` about the axis normal to the (i, j) coordinate plane, turning
    axis i towards axis j."""
    a = np.asarray(a, float)
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (3, 3))
    k = 3 - i - j
    m[..., k, k] = 1.0
    m[..., i, i], m[..., i, j], m[..., j, i], m[..., j, j] = c, -s, s, c
    return m


def rot_x(a):
    return _about_axis(a, 1, 2)


def rot_y(a):
    return _about_axis(a, 2, 0)


def rot_z(a):
    return _about_axis(a, 0, 1)


def axis_angle(axis, angle):
    """Rotation matrices about unit `axis` (..., 3) by `angle` (...) (Rodrigues)."""
    axis = np.asarray(axis, float)
    angle = np.asarray(angle, float)
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    m = np.empty(np.broadcast(x, angle).shape + (3, 3))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 2] = t * x * x + c, t * x * y - s * z, t * x * z + s * y
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 2] = t * x * y + s * z, t * y * y + c, t * y * z - s * x
    m[..., 2, 0], m[..., 2, 1], m[..., 2, 2] = t * x * z - s * y, t * y * z + s * x, t * z * z + c
    return m


def body_rotation(yaw, pitch=0.0, roll=0.0):
    """Rest space -> world for a body heading `yaw`, forward axis pitched up by `pitch`, left side
    raised by `roll` (all radians, broadcast together)."""
    yaw, pitch, roll = np.broadcast_arrays(
        np.asarray(yaw, float), np.asarray(pitch, float), np.asarray(roll, float)
    )
    cz, sz = np.cos(yaw), np.sin(yaw)
    cy, sy = np.cos(-pitch), np.sin(-pitch)
    cx, sx = np.cos(roll), np.sin(roll)
    # rot_z(yaw) @ rot_y(-pitch) @ rot_x(roll) written out (stacks of 3x3 products are slow),
    # its columns then taken as REST_TO_TRAVEL takes them: rest x <- left, rest y <- -forward
    m = np.empty(yaw.shape + (3, 3))
    a, b = cz * sy, sz * sy
    m[..., 0, 1], m[..., 1, 1], m[..., 2, 1] = -(cz * cy), -(sz * cy), sy
    m[..., 0, 0], m[..., 1, 0], m[..., 2, 0] = a * sx - sz * cx, b * sx + cz * cx, cy * sx
    m[..., 0, 2], m[..., 1, 2], m[..., 2, 2] = a * cx + sz * sx, b * cx - cz * sx, cy * cx
    return m


def surface_angles(normal, yaw):
    """(pitch, roll) of a body heading `yaw` standing on a plane with unit `normal`, so that
    `body_rotation(yaw, pitch, roll)` maps the rest up axis onto `normal`."""
    n = np.asarray(normal, float)
    c, s = np.cos(yaw), np.sin(yaw)
    nx = c * n[..., 0] + s * n[..., 1]  # normal in the heading frame
    ny = -s * n[..., 0] + c * n[..., 1]
    nz = n[..., 2]
    roll = np.arcsin(np.clip(-ny, -1.0, 1.0))
    pitch = np.arctan2(-nx, nz)
    return pitch, roll


def dot(a, b):
    """Dot products over the last axis. A matmul with ones: numpy reduces a length-3 axis
    several times slower than it multiplies, and these run on every IK sample."""
    return (a * b) @ np.ones(np.shape(a)[-1])


def norm(v):
    """Lengths of vectors (..., k)."""
    return np.sqrt(dot(v, v))


def normalize(v):
    v = np.asarray(v, float)
    n = norm(v)[..., None]
    return v / np.where(n > 1e-12, n, 1.0)


def rotation_between(a, b):
    """Smallest rotation taking unit vectors `a` onto `b` (..., 3) -> (..., 3, 3)."""
    a, b = normalize(a), normalize(b)
    axis = np.cross(a, b)
    s = norm(axis)
    c = dot(a, b)
    # for opposite vectors pick any perpendicular axis
    fallback = np.cross(a, np.array([1.0, 0.0, 0.0]))
    small = np.linalg.norm(fallback, axis=-1, keepdims=True) < 1e-6
    fallback = np.where(small, np.cross(a, np.array([0.0, 1.0, 0.0])), fallback)
    axis = np.where((s < 1e-9)[..., None], fallback, axis)
    return axis_angle(normalize(axis), np.arctan2(s, c))


def rigid(rotation, translation):
    """4x4 transforms from (..., 3, 3) rotations and (..., 3) translations."""
    rotation = np.asarray(rotation, float)
    translation = np.asarray(translation, float)
    shape = np.broadcast_shapes(rotation.shape[:-2], translation.shape[:-1])
    m = np.zeros(shape + (4, 4))
    m[..., :3, :3] = rotation
    m[..., :3, 3] = translation
    m[..., 3, 3] = 1.0
    return m


def about_point(rotation, rest_point, world_point):
    """Rigid transform that rotates by `rotation` and carries `rest_point` onto `world_point`."""
    rotation = np.asarray(rotation, float)
    return rigid(rotation, np.asarray(world_point) - rotate(rotation, rest_point))


def rotate(rotation, points):
    """Rotations (..., 3, 3) applied to points (..., 3)."""
    return np.einsum("...ij,...j->...i", rotation, points)


def apply(transform, points):
    """Apply (..., 4, 4) transforms to (..., 3) points."""
    transform = np.asarray(transform)
    return rotate(transform[..., :3, :3], points) + transform[..., :3, 3]


def sandwich(left, stack, right):
    """left @ stack @ right for one pair of (k, k) matrices and a stack (..., k, k), as two
    large matrix products (numpy multiplies a stack of small matrices one at a time)."""
    k = stack.shape[-1]
    stack = np.asarray(stack, float)
    out = (stack.reshape(-1, k) @ right).reshape(stack.shape)  # every row times right
    cols = np.swapaxes(out, -1, -2).reshape(-1, k) @ np.asarray(left).T  # every column: left @ it
    return np.swapaxes(cols.reshape(stack.shape), -1, -2)


def relative_rigid(parent, child):
    """parent⁻¹ · child for rigid transforms, the translations subtracted before rotating: far
    from the origin this keeps the relative offset exact (a general inverse, or a transposed
    rotation times a large translation, would leave roundoff of the distance's size)."""
    r = np.swapaxes(parent[..., :3, :3], -1, -2)
    offset = child[..., :3, 3] - parent[..., :3, 3]
    return rigid(r @ child[..., :3, :3], (r @ offset[..., None])[..., 0])


# Shepperd's branches: per largest component, which pair of opposite entries gives each component
_SHEPPERD = (("", "x", "y", "z"), ("x", "", "xy", "xz"), ("y", "xy", "", "yz"), ("z", "xz", "yz", ""))


def quaternion_from_matrix(m):
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (w, x, y, z), w >= 0."""
    m = np.asarray(m, float)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    trace = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    candidates = np.stack(
        [
            1.0 + trace,
            1.0 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2],
            1.0 - m[:, 0, 0] + m[:, 1, 1] - m[:, 2, 2],
            1.0 - m[:, 0, 0] - m[:, 1, 1] + m[:, 2, 2],
        ],
        axis=-1,
    )
    best = np.argmax(candidates, axis=-1)
    r = np.sqrt(np.maximum(np.take_along_axis(candidates, best[:, None], -1)[:, 0], 1e-300))
    h = 0.5 / r
    # one branch per largest component (Shepperd's method: no division by a small number), each
    # computed only for its own matrices: the largest component 0.5 r, the others h times a
    # difference or sum of two opposite entries
    pairs = {
        "x": m[:, 2, 1] - m[:, 1, 2],
        "y": m[:, 0, 2] - m[:, 2, 0],
        "z": m[:, 1, 0] - m[:, 0, 1],
        "xy": m[:, 0, 1] + m[:, 1, 0],
        "xz": m[:, 0, 2] + m[:, 2, 0],
        "yz": m[:, 1, 2] + m[:, 2, 1],
    }
    q = np.empty((len(m), 4))
    for k, row in enumerate(_SHEPPERD):
        mine = np.nonzero(best == k)[0]
        if len(mine):
            q[mine] = np.stack([0.5 * r[mine] if not p else pairs[p][mine] * h[mine] for p in row], -1)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[:, :1] < 0, -q, q).reshape(shape + (4,))


def continuous_quaternions(q, axis=0):
    """Flip signs along `axis` so consecutive quaternions lie in the same hemisphere (no keyframe
    interpolation the long way round)."""
    q = np.moveaxis(np.array(q, float), axis, 0)
    # each sign is the previous one times the sign of the original neighbours' dot product
    turns = np.where(dot(q[1:], q[:-1]) < 0, -1.0, 1.0)
    q[1:] *= np.cumprod(turns, axis=0)[..., None]
    return np.moveaxis(q, 0, axis)


def nearest_rotation(m):
    """The rotation matrices (..., 3, 3) nearest to `m` (Frobenius norm): Blender's float32 rest
    and object matrices leave pose bases orthonormal only to ~1e-7, which Euler angles near
    gimbal lock amplify into millimetres. Newton's polar iteration X <- (X + X⁻ᵀ) / 2, with
    X⁻ᵀ from cross products, converges in two or three steps from so near and costs a few
    elementwise products per matrix; matrices it does not settle (far from a rotation, or a
    reflection) take the SVD. Iterated on the nine entries as rows (9, N): contiguous arrays
    instead of strided entries of (N, 3, 3)."""
    m = np.asarray(m, float)
    x = np.ascontiguousarray(m.reshape(-1, 9).T)
    for _ in range(6):
        det, cof = _cofactors(x)
        nxt = 0.5 * (x + cof / np.where(det > 0, det, 1.0))
        moved = np.abs(nxt - x).max(axis=0, initial=0.0)
        x = nxt
        if moved.max(initial=0.0) < 1e-15:
            break
    x = x.T.reshape(m.shape)
    bad = ~((moved < 1e-15) & (det > 0)).reshape(m.shape[:-2])
    if bad.any():
        u, _, vt = np.linalg.svd(m[bad])
        d = np.sign(np.linalg.det(u @ vt))
        u[..., :, -1] *= d[..., None]
        x[bad] = u @ vt
    return x


def _cofactors(x):
    """(det, cofactor matrix) of 3x3 matrices given as their nine entries, row by row, in
    rows (9, N), written out: the cofactor's rows are cross products of the other two rows,
    so x⁻ᵀ = cofactor / det."""
    a, b, c, d, e, f, g, h, i = x
    cof = np.empty_like(x)
    cof[0], cof[1], cof[2] = e * i - f * h, f * g - d * i, d * h - e * g
    cof[3], cof[4], cof[5] = c * h - b * i, a * i - c * g, b * g - a * h
    cof[6], cof[7], cof[8] = b * f - c * e, c * d - a * f, a * e - b * d
    return a * cof[0] + b * cof[1] + c * cof[2], cof


def rotation_angle(m):
    """Angle (radians) of rotation matrices (..., 3, 3)."""
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    return np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0))


def matrix_from_quaternion(q) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    w, x, y, z = np.moveaxis(np.asarray(q, np.float64), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def slerp(q0, q1, t: float) -> np.ndarray:
    """Unit quaternions (..., 4) `t` of the way from q0 to q1 along the shorter arc."""
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0.0, -q1, q1)
    theta = np.arccos(np.clip(np.abs(dot), 0.0, 1.0))
    sin = np.sin(theta)
    near = sin < 1e-9  # (almost) the same rotation: linear is exact enough
    safe = np.where(near, 1.0, sin)
    a = np.where(near, 1.0 - t, np.sin((1.0 - t) * theta) / safe)
    b = np.where(near, t, np.sin(t * theta) / safe)
    return normalize(a * q0 + b * q1)


EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
_AXIS = {"X": 0, "Y": 1, "Z": 2}
_ROT = {"X": rot_x, "Y": rot_y, "Z": rot_z}


def matrix_from_euler(angles, order: str = "XYZ") -> np.ndarray:
    """(F, 3) Euler angles (x, y, z) in one of Blender's rotation orders -> (F, 3, 3). Blender's
    'XYZ' turns about X first: R = Rz·Ry·Rx."""
    angles = np.asarray(angles, float)
    m = np.broadcast_to(np.eye(3), (len(angles), 3, 3))
    for axis in order:
        m = _ROT[axis](angles[:, _AXIS[axis]]) @ m
    return m


def euler_from_matrix(m, order: str) -> np.ndarray:
    """(F, 3, 3) rotations -> (F, 3) Euler angles (x, y, z) in Blender's rotation `order`, made
    continuous over frames: of the two angle triples that give each rotation, the one nearest the
    previous frame's, then unwrapped, so keys never flip by π or jump by 2π and in-between frames
    interpolate between neighbouring poses (Blender's `to_euler(order, compat)`, vectorised). At
    gimbal lock (middle angle ±90°) the third angle is 0 and the first carries the rotation."""
    m = np.asarray(m, float)
    i, j, k = (_AXIS[a] for a in order)
    parity = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    cy = np.hypot(m[:, i, i], m[:, j, i])
    locked = cy < 1e-12
    first = np.empty((len(m), 3))
    first[:, i] = np.where(
        locked, np.arctan2(-parity * m[:, j, k], m[:, j, j]), np.arctan2(parity * m[:, k, j], m[:, k, k])
    )
    first[:, j] = np.arctan2(-parity * m[:, k, i], cy)
    first[:, k] = np.where(locked, 0.0, np.arctan2(parity * m[:, j, i], m[:, i, i]))
    second = first + np.pi
    second[:, j] = np.pi - first[:, j]  # (a + π, π - b, c + π): the same rotation
    second = np.where(locked[:, None], first, second)
    # the branch flips where the other triple of this frame is nearer the last frame's
    flip = _angle_distance(second[1:], first[:-1]) < _angle_distance(first[1:], first[:-1])
    branch = np.concatenate([[False], np.cumsum(flip) % 2 == 1])
    return np.unwrap(np.where(branch[:, None], second, first), axis=0)


def _angle_distance(a, b):
    """Summed distance of angle triples, each difference taken the short way round."""
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi).sum(-1)


def axis_angle_from_matrix(m) -> np.ndarray:
    """(F, 3, 3) rotations -> (F, 4) axis-angle (angle, x, y, z) continuous over frames: the
    angle grows past π rather than jumping, the axis keeps its side (a turn of -θ about -a is
    the same), and where a frame's angle is 0 its axis is its neighbour's."""
    q = continuous_quaternions(quaternion_from_matrix(m))
    v = q[:, 1:]
    s = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 0])
    valid = s > 1e-9
    idx = np.maximum.accumulate(np.where(valid, np.arange(len(q)), 0))
    axis = np.where(valid[:, None], v / np.where(valid, s, 1.0)[:, None], [0.0, 0.0, 1.0])[idx]
    turn = np.where(np.sum(axis[1:] * axis[:-1], axis=1) < 0, -1.0, 1.0)
    sign = np.concatenate([[1.0], np.cumprod(turn)])
    return np.column_stack([angle * sign, axis * sign[:, None]])
