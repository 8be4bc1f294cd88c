"""The valley search of the pelvis (paper §5.2, eq. 3 and figure 5).

Each valley (the pelvis at mid double support) lies somewhere in area A between its two summits.
A two-level 5 x 5 grid search keeps the curve that minimises eq. 3, the weighted squared angular
accelerations of the support legs' hip, knee and ankle (trailing leg from mid to end of its
support, leading leg from the start to the middle of its support), each candidate evaluated by
leg IK at sampled times. Candidates the legs cannot reach score infinity and drop out. On level
ground a candidate also pays for a leading knee bent beyond LANDING_KNEE at heel strike or
LOADING_KNEE in loading response (what a gait lab sees: Schwartz et al. 2008), so the pelvis is
as high at contact as the legs allow.

The search is vectorised over candidates, time samples and steps: moving a valley moves its two
segments' inner end points rigidly, so a candidate curve is base + δ · basis weight.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ..low.determinants import MDS
from ..shared.ik import (
    body_axes,
    knee_direction,
    knee_hip_distance,
    leg_angles_axes,
    legs_by_side,
    two_bone_parts,
)
from ..shared.skeleton import RigGeometry
from ..shared.transforms import apply, rotate
from .pelvis import PelvisModel
from .stance import StanceModel, level_steps

GRID = 5  # cells per side, per level (figure 5)
DEPTH = 0.042  # area A reaches this share of the leg length (3.9 cm at 1.75 m) below the lower
# summit: with the summit's own rise that gives the physiological 4-5 cm vertical excursion. Eq. 3
# alone favours ever deeper valleys (bent knees keep IK angles insensitive), so A, not the
# objective, bounds it.
# On level steady steps the valley also lies at least this share of the step's compass-gait drop
# (straight legs, figure 3: 3.5 cm at 1.75 m and eq. 1's step) below the summit, at most
# SHALLOW_CAP of DEPTH: eq. 3 alone kept some rigs' pelvis nearly level (1.5-2 cm)
SHALLOW = 0.46
SHALLOW_CAP = 0.9
REFERENCE_KNEE = np.radians(5.0)  # the support knee at the summits A is measured from
SPAN = 0.15  # and this share of the step either side of the profile's mid double support
SAMPLES = 12  # IK evaluations per support-leg portion
# valleys scored at a time: with 25 candidates 38400 IK samples, arrays of 300 kB that stay in
# the processor's cache (all 102 of bench's course at once took 1.35x as long) and bound a long
# walk's memory
BATCH = 64
REACH_SLACK = 0.01  # share of the leg a candidate may overreach (the final reach check lowers it)
REACH_PENALTY = 1e7
SEARCH_SOFT = 0.97  # share of the reach from which the search's IK eases into extension
# the leading leg lands nearly straight and flexes into loading response no more than a gait lab
# sees (Schwartz et al. 2008: about 5° at heel strike, 15-20° peak): valleys that keep the pelvis
# lower pay for it (the §6.1 determinants, heel rise of the trailing leg above all, let it be high)
LANDING_KNEE = np.radians(9.0)
LOADING_KNEE = np.radians(22.0)
LANDING_PENALTY = 3e4


@dataclass
class ValleyProblem:
    """Everything eq. 3 needs for every valley, sampled once (candidates only move the valley)."""

    steps: np.ndarray  # MDS key indices
    times: np.ndarray  # (n, 2, M) trailing-leg and leading-leg sample times
    base: np.ndarray  # (n, 2, M, 3) pelvis (s, lat, z) of the provisional curve at those times
    weight: np.ndarray  # (n, 2, M) how much of the valley's displacement each sample follows
    ankle: np.ndarray  # (n, 2, M, 3) support ankle positions
    leg_side: np.ndarray  # (n, 2) 0 = L, 1 = R
    nominal: np.ndarray  # (n, 2) provisional valley (s, z)
    area: np.ndarray  # (n, 2, 2) [[s_lo, s_hi], [z_lo, z_hi]]
    # fixed per sample (a candidate moves the pelvis by centimetres, its heading by nothing):
    hip_offset: np.ndarray = None  # (n, 2, M, 3) support hip relative to the pelvis point, world
    pelvis_axes: tuple = None  # ((n, 2, M, 3) forward, up)
    foot_axes: tuple = None  # ((n, 2, M, 3) forward, up)
    knee_dir: np.ndarray = None  # (n, 2, M, 3)
    level: np.ndarray = None  # (n,) 1 where both feet are on level ground: the landing rule holds
    # (n, 2) each portion's sample where the provisional hip is farthest from the ankle
    probe: np.ndarray = None

    def subset(self, rows) -> ValleyProblem:
        """The problem restricted to some valleys (every per-valley array sliced)."""

        def take(value):
            return tuple(v[rows] for v in value) if isinstance(value, tuple) else value[rows]

        return ValleyProblem(**{f.name: take(getattr(self, f.name)) for f in fields(self)})


def valley_problem(
    model: PelvisModel, stance: StanceModel, rig: RigGeometry, legs, summit_knee: float = REFERENCE_KNEE
) -> ValleyProblem:
    """Eq. 3's samples for every valley; `summit_knee` (radians) is the support knee at the
    summits (the "knee at mid-stance" slider)."""
    keys, curve, plan = model.curve.keys, model.curve, model.plan
    mds = np.nonzero(keys.kind == MDS)[0]
    trail = keys.foot[mds - 1]  # footprint n (support at the previous MS)
    lead = keys.foot[mds]  # footprint n + 1
    M = SAMPLES
    lin = np.linspace(0.0, 1.0, M)
    t_trail = keys.t[mds - 1][:, None] + (plan.toe_off[trail] - keys.t[mds - 1])[:, None] * lin
    t_lead = plan.heel_strike[lead][:, None] + (keys.t[mds + 1] - plan.heel_strike[lead])[:, None] * lin
    times = np.stack([t_trail, t_lead], axis=1)
    seg, u = curve.locate(times)
    base = curve.point(seg, u)
    into = seg == (mds - 1)[:, None, None]  # segment ending at the valley
    weight = np.where(
        into,
        3 * u * u * (1 - u) + u**3,
        np.where(seg == mds[:, None, None], (1 - u) ** 3 + 3 * u * (1 - u) ** 2, 0.0),
    )
    feet = np.stack([trail, lead], axis=1)[:, :, None] * np.ones(M, int)
    phi = stance.angle(feet, times)
    t_foot, _ = stance.transforms(feet, phi)
    leg_side = plan.side[np.stack([trail, lead], axis=1)]
    ankle_rest = np.stack([legs[0].ankle, legs[1].ankle])[leg_side][:, :, None, :]
    ankle = apply(t_foot, ankle_rest)
    area, level = _area(model, rig, legs, mds, trail, lead, summit_knee)
    nominal = np.column_stack([keys.s[mds], keys.z[mds]])
    _, rot = model.world(base, times)
    hip_offset = rotate(rot, model.hip_offsets[leg_side][:, :, None, :])
    foot_rot = t_foot[..., :3, :3]
    probe = np.argmax(_apart(_hips(model, base, weight, hip_offset, 0.0, 0.0), ankle), axis=-1)
    return ValleyProblem(
        mds,
        times,
        base,
        weight,
        ankle,
        leg_side,
        nominal,
        area,
        hip_offset,
        body_axes(rot),
        body_axes(foot_rot),
        knee_direction(foot_rot),
        level,
        probe,
    )


def _area(model: PelvisModel, rig: RigGeometry, legs, mds, trail, lead, summit_knee):
    """Area A of every valley ((n, 2, 2): [[s_lo, s_hi], [z_lo, z_hi]]) and which steps are level.

    The valley lies below the lower summit by at most DEPTH of the leg, and within SPAN of the
    step around where the generic profile puts the pelvis at mid double support; on level steady
    steps at least SHALLOW of the compass gait's drop below it (the pelvis rises and falls 4-5 cm
    as in normal gait). Measured from the summit a REFERENCE_KNEE support knee gives: a stiffer
    knee at mid-stance lifts the summit, not the valley the legs reach at double support."""
    keys, plan = model.curve.keys, model.plan
    s_a, s_b = keys.s[mds - 1], keys.s[mds + 1]
    top = np.minimum(keys.z[mds - 1], keys.z[mds + 1])
    mid = s_a + (s_b - s_a) * float(model.curve.profile.D(0.5))
    half = SPAN * (s_b - s_a)
    leg = rig.leg_length
    compass = leg - np.sqrt(np.maximum(leg * leg - (0.5 * (s_b - s_a)) ** 2, 0.0))
    level = level_steps(plan, trail, lead).astype(float)
    lift = level * (knee_hip_distance(legs[0], summit_knee) - knee_hip_distance(legs[0], REFERENCE_KNEE))
    steady = np.ones(len(mds))
    steady[:1] = steady[-1:] = 0.0  # starting and stopping steps keep the whole of A
    shallow = level * steady * np.minimum(SHALLOW * compass, SHALLOW_CAP * DEPTH * leg)
    z = np.stack([top - lift - DEPTH * leg, top - lift - shallow], -1)
    return np.stack([np.stack([mid - half, mid + half], -1), z], axis=1), level


def valley_scores(model: PelvisModel, vp: ValleyProblem, legs, weights, cand_s, cand_z):
    """Eq. 3 for candidate valleys (n, C) of every step: weighted sum over both support-leg
    portions of the squared angular accelerations of hip, knee and ankle. inf if unreachable.
    Steps go BATCH at a time, so a long walk's temporaries stay a few megabytes each."""
    n = len(vp.steps)
    if n <= BATCH:
        return _scores(model, vp, legs, weights, cand_s, cand_z)
    parts = [slice(a, a + BATCH) for a in range(0, n, BATCH)]
    return np.concatenate([_scores(model, vp.subset(p), legs, weights, cand_s[p], cand_z[p]) for p in parts])


def _scores(model: PelvisModel, vp: ValleyProblem, legs, weights, cand_s, cand_z):
    """valley_scores of one batch of steps, computed per component: every candidate's reach at
    its valley's probe samples first (out of reach there is out of reach: the reach test takes
    the farthest sample), over all samples for the others, and eq. 3's IK only for the
    candidates within reach everywhere (about half of them)."""
    reach = legs_by_side(legs, vp.leg_side).reach  # (n, 2)
    ds, dz = cand_s - vp.nominal[:, 0:1], cand_z - vp.nominal[:, 1:2]  # (n, C)
    at = (np.arange(len(ds))[:, None], np.arange(2), vp.probe)  # each portion's probe sample
    probe = _hips(
        model, *(a[at][:, None] for a in (vp.base, vp.weight, vp.hip_offset)), ds[..., None], dz[..., None]
    )
    probed = _apart(probe, vp.ankle[at][:, None]) / reach[:, None] - 1.0  # (n, C, 2)
    alive = np.nonzero((probed <= REACH_SLACK).all(axis=2))  # (valley, candidate) pairs
    rows, total = alive[0], np.full(ds.shape, np.inf)
    hip = _hips(
        model,
        vp.base[rows],
        vp.weight[rows],
        vp.hip_offset[rows],
        ds[alive][:, None, None],
        dz[alive][:, None, None],
    )
    # out of reach: beyond the slack the final reach check absorbs, the candidate drops;
    # within it, a steep penalty keeps the search in the reachable part of A
    excess = np.max(_apart(hip, vp.ankle[rows]), axis=-1) / reach[rows] - 1.0  # (K, 2)
    within = np.nonzero((excess <= REACH_SLACK).all(axis=1))[0]
    if len(within):
        hip = [c[within] for c in hip]  # (K, 2, M)
        total[alive[0][within], alive[1][within]] = _eq3(vp, rows[within], legs, weights, hip, excess[within])
    return total


def _hips(model: PelvisModel, base, weight, offset, ds, dz):
    """Hip components of valleys moved by (ds, dz): the provisional pelvis `base` (s, lat, z)
    at samples that follow `weight` of the move, in the world, plus the hip `offset`."""
    s = base[..., 0] + weight * ds
    z = base[..., 2] + weight * dz
    x, y = model.plan.path.to_world(s, base[..., 1])
    return [x + offset[..., 0], y + offset[..., 1], z + offset[..., 2]]


def _apart(hip, ankle):
    """Distances of hip components from ankle vectors."""
    d = [hip[i] - ankle[..., i] for i in range(3)]
    return np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)


def _eq3(vp: ValleyProblem, rows, legs, weights, hip, excess):
    """Eq. 3 (plus the reach and landing penalties) of K candidates of valleys `rows`, their
    hips (components (K, 2, M)) and their reach excess (K, 2)."""
    ankle = [vp.ankle[rows, ..., i] for i in range(3)]
    leg = legs_by_side(legs, vp.leg_side[rows][..., None])
    # soft IK: near full extension the knee eases instead of locking, so the score varies
    # smoothly with the candidate (a locked knee makes eq. 3 jump between neighbouring cells)
    forward = [vp.knee_dir[rows, ..., i] for i in range(3)]
    knee = two_bone_parts(leg.thigh, leg.shin, leg.reach, hip, ankle, forward, SEARCH_SOFT)[0]
    angles = leg_angles_axes(
        leg, hip, knee, ankle, *(a[rows] for a in vp.pelvis_axes), *(a[rows] for a in vp.foot_axes)
    )
    h = ((vp.times[rows, :, -1] - vp.times[rows, :, 0]) / (SAMPLES - 1))[..., None]  # (K, 2, 1)
    score = 0.0
    for wgt, ang in zip(weights, angles):
        acc = (ang[..., 2:] - 2 * ang[..., 1:-1] + ang[..., :-2]) / h**2
        score = score + wgt * np.sum(acc**2 * h, axis=-1)  # (K, 2)
    score = score + REACH_PENALTY * np.maximum(excess, 0.0) ** 2
    return score.sum(axis=1) + LANDING_PENALTY * vp.level[rows] * _landing_excess(angles[1][:, 1])


def _landing_excess(knee):
    """Squared excess (radians², (n, C)) of the leading leg's knee (n, C, M) over its landing
    value at heel strike (the first sample) and its loading-response bound after it."""
    at_strike = np.maximum(knee[..., 0] - LANDING_KNEE, 0.0) ** 2
    loading = np.sum(np.maximum(knee[..., 1:] - LOADING_KNEE, 0.0) ** 2, axis=-1) / (knee.shape[-1] - 1)
    return at_strike + loading


def search_valleys(model: PelvisModel, vp: ValleyProblem, legs, weights, retries: int = 3):
    """Two-level 5 x 5 grid search of area A (figure 5). Returns (s, z) per valley and the score.

    Where no candidate of A is reachable, A is moved down by its own height and searched again
    (at most `retries` times); a valley still unreachable keeps its provisional place and the
    pelvis reach check lowers it later.
    """
    n = len(vp.steps)
    chosen, score = vp.nominal.copy(), np.full(n, np.inf)
    area = vp.area.copy()
    todo = np.arange(n)
    for _ in range(retries + 1):
        if not len(todo):
            break
        sub = replace(vp.subset(todo), area=area[todo])
        c, sc = _two_level(model, sub, legs, weights)
        ok = np.isfinite(sc)
        chosen[todo[ok]], score[todo[ok]] = c[ok], sc[ok]
        todo = todo[~ok]
        height = area[todo, 1, 1] - area[todo, 1, 0]
        area[todo, 1] -= height[:, None]
    return chosen, score


def _two_level(model, vp, legs, weights):
    n = len(vp.steps)
    lo = vp.area[:, :, 0]
    span = vp.area[:, :, 1] - lo
    cells = (np.arange(GRID) + 0.5) / GRID
    gi, gj = np.meshgrid(cells, cells, indexing="ij")
    gi, gj = gi.ravel(), gj.ravel()
    # level 1: centroids of the 5 x 5 cells of A
    cs = lo[:, 0:1] + span[:, 0:1] * gi
    cz = lo[:, 1:2] + span[:, 1:2] * gj
    sc = valley_scores(model, vp, legs, weights, cs, cz)
    best = np.argmin(sc, axis=1)
    # level 2: the best cell subdivided into 5 x 5
    cell_lo_s = lo[:, 0] + span[:, 0] * (best // GRID) / GRID
    cell_lo_z = lo[:, 1] + span[:, 1] * (best % GRID) / GRID
    cs2 = cell_lo_s[:, None] + span[:, 0:1] / GRID * gi
    cz2 = cell_lo_z[:, None] + span[:, 1:2] / GRID * gj
    sc2 = valley_scores(model, vp, legs, weights, cs2, cz2)
    best2 = np.argmin(sc2, axis=1)
    rows = np.arange(n)
    return np.column_stack([cs2[rows, best2], cz2[rows, best2]]), sc2[rows, best2]


def exhaustive_grid(vp: ValleyProblem):
    """The 625 fine-cell centroids of area A (25 x 25), for checking the two-level search."""
    fine = (np.arange(GRID * GRID) + 0.5) / (GRID * GRID)
    gi, gj = np.meshgrid(fine, fine, indexing="ij")
    lo = vp.area[:, :, 0]
    span = vp.area[:, :, 1] - lo
    return lo[:, 0:1] + span[:, 0:1] * gi.ravel(), lo[:, 1:2] + span[:, 1:2] * gj.ravel()
