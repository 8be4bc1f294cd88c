"""The swing stage (paper §5.3, then the legs by IK): swing feet over the support, pelvis and legs
at every frame.

The swing feet are fitted (swing.py) on the support stage's pelvis; then, frame by frame, the
pelvis comes down a little where a planted (or landing) leg could not reach its ankle, and both
legs are solved by analytic IK from the hips to the feet. A swinging leg eases into extension
instead (soft IK): its foot follows the shin where it cannot reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..high.planner import Plan
from ..low.determinants import Determinants
from ..shared.curves import smoothstep
from ..shared.ik import knee_direction, leg_angles, solve_leg
from ..shared.skeleton import SEGMENT_INDEX, SEGMENTS, SIDES
from ..shared.transforms import about_point, apply
from .stance import StanceModel, level_steps
from .support import Support
from .swing import SwingModel

SWING_SOFT = 0.985  # swing legs ease into extension from this share of their reach (ik.soft_reach)
# the last shares of a swing: over LANDING_EASE the leg's easing fades out (gone by the last
# LANDING_REACH), and over LANDING_REACH the pelvis comes down if the leg could not reach its
# landing (no foot snap at touch-down)
LANDING_EASE = 0.3
LANDING_REACH = 0.1
# and the first LIFT_REACH share: the foot just lifted off still touches (swing.PIN_TOUCH holds its
# ball), so the pelvis comes down there too if the leg could not reach it (no slide at lift-off)
LIFT_REACH = 0.1
# the share of its reach a leg on (or landing on) the ground may extend to before the pelvis comes
# down: on level steps 0.999 leaves a 5° knee, the knee at heel strike of normal gait (Schwartz
# et al. 2008; at 0.998, a 7.4° knee, the landing leg met the ground at 11° with the pelvis still
# coming down); stairs and slopes keep 0.998 (straighter, the knee reaching down onto a lower tread
# turned 41° in a frame)
GROUND_REACH = 0.999
GROUND_REACH_CLIMBING = 0.998


@dataclass
class LowerBody:
    """The legs and pelvis of a walk (§5 and §6.1), ready for the upper body."""

    plan: Plan
    times: np.ndarray
    transforms: np.ndarray  # (F, 18, 4, 4) with pelvis and legs filled in
    determinants: Determinants
    heading: np.ndarray
    hip_flexion: np.ndarray
    heel_down: np.ndarray
    ball_down: np.ndarray
    diagnostics: dict
    swing_fit: tuple = None  # (what the swings were fitted on, SwingModel): a clearance change re-fits it


def build_lower_body(support: Support, terrain, settings, fps: float, profile, last=None) -> LowerBody:
    """The swing stage for `support` over `terrain` with the swing settings of `settings`, at
    `fps` frames per second; `profile` is the generic swing displacement-time profile (eq. 4).
    Where only the clearance changed, the `last` result's swings are re-fitted on their rows."""
    st = settings
    fitted_on = (support, terrain, profile, st.swing_knee)
    kept = None
    if last is not None and last.swing_fit is not None:
        was = last.swing_fit[0]
        if all(a is b for a, b in zip(was[:3], fitted_on[:3])) and was[3] == fitted_on[3]:
            kept = last.swing_fit[1]
    plan, model, legs = support.plan, support.model, support.legs

    def hips_at(t):
        (pos, rot), _ = model.state(t)
        return model.hips(pos, rot)

    # §5.3 swing feet; their stance model lands flat where a foot steps down past an edge
    swing = SwingModel.build(
        support.stance,
        legs,
        lambda side, t: hips_at(t)[..., side, :],
        terrain,
        st.clearance,
        np.radians(st.swing_knee),
        profile,
        kept,
    )
    n_frames = int(np.floor(plan.end_time * fps + 1e-9)) + 1
    times = np.arange(n_frames) / fps
    T = np.zeros((n_frames, len(SEGMENTS), 4, 4))
    feet, heel_down, ball_down, ground_reach, soft = _feet(plan, swing.stance, swing, times)
    ankles = np.stack([apply(feet[s][0], legs[s].ankle) for s in (0, 1)], axis=1)
    hips, rot, slz, drop = _pelvis_frames(model, swing, legs, ankles, fps, ground_reach, T)
    hip_flex, reached, shortfall = _leg_frames(legs, swing.stance, feet, hips, ankles, rot, soft, T)
    diagnostics = {
        "valley_scores": support.valley_scores,
        "valleys": support.valleys,
        "swing_clearance": swing.clearance,
        "swing_heights": swing.heights,
        "reach_drop_max": float(drop.max(initial=0.0)),
        "unreached_frames": int((~reached).sum()),
        "swing_shortfall": shortfall,
        "pelvis_keys": support.keys,
        "place_on": swing.stance.place_on,
        "lift_off": swing.stance.lift_off,
    }
    return LowerBody(
        plan,
        times,
        T,
        support.determinants,
        plan.path.heading(slz[:, 0]),
        hip_flex,
        heel_down,
        ball_down,
        diagnostics,
        (fitted_on, swing),
    )


def _pelvis_frames(model, swing, legs, ankles, fps, ground_reach, T):
    """Pelvis at every frame, lowered where a planted leg would not reach; fills T's pelvis and
    returns (world hips (F, 2, 3), pelvis rotations, route coordinates, the drop). The pelvis
    before lowering is kept by the swing's re-fits."""
    times = np.arange(len(T)) / fps
    (pos, rot), slz = swing.kept(("pelvis", times.tobytes()), lambda: model.state(times))
    drop = _reach_drop(model.hips(pos, rot), ankles, legs, fps, ground_reach)
    pos = pos.copy()
    pos[:, 2] -= drop
    T[:, SEGMENT_INDEX["pelvis"]] = about_point(rot, model.hip_center, pos)
    return model.hips(pos, rot), rot, slz, drop


def _leg_frames(legs, stance: StanceModel, feet, hips, ankles, rot, soft, T):
    """Both legs by IK at every frame; fills T's thigh, shin, foot and toe and returns the hip
    flexion (F, 2), which frames reached their ankle exactly, and how far an eased swing foot is
    from its trajectory."""
    n_frames = len(T)
    hip_flex = np.zeros((n_frames, 2))
    reached = np.ones((n_frames, 2), bool)
    shortfall = np.zeros((n_frames, 2))
    for s_idx, side in enumerate(SIDES):
        leg, rest_mtp = legs[s_idx], stance.feet[s_idx].mtp
        t_foot, t_toe = feet[s_idx]
        forward = knee_direction(t_foot[:, :3, :3])
        knee, r_thigh, r_shin, reached[:, s_idx] = solve_leg(
            leg, hips[:, s_idx], ankles[:, s_idx], forward, soft[:, s_idx]
        )
        if not reached[:, s_idx].all():  # an eased swing leg: the foot follows the shin
            shin_end = apply(about_point(r_shin, leg.knee, knee), leg.ankle)
            shortfall[:, s_idx] = np.linalg.norm(shin_end - ankles[:, s_idx], axis=1)
            t_foot = about_point(t_foot[:, :3, :3], leg.ankle, shin_end)
            t_toe = about_point(t_toe[:, :3, :3], rest_mtp, apply(t_foot, rest_mtp))
        T[:, SEGMENT_INDEX[f"thigh.{side}"]] = about_point(r_thigh, leg.hip, hips[:, s_idx])
        T[:, SEGMENT_INDEX[f"shin.{side}"]] = about_point(r_shin, leg.knee, knee)
        T[:, SEGMENT_INDEX[f"foot.{side}"]] = t_foot
        T[:, SEGMENT_INDEX[f"toe.{side}"]] = t_toe
        hip_flex[:, s_idx] = leg_angles(leg, hips[:, s_idx], knee, ankles[:, s_idx], rot, t_foot[:, :3, :3])[
            0
        ]
    return hip_flex, reached, shortfall


def _feet(plan: Plan, stance: StanceModel, swing: SwingModel, times):
    """Foot and toe transforms of both feet at every frame, contact flags, the share of its
    reach each leg must be reached within (GROUND_REACH on level steps, GROUND_REACH_CLIMBING
    elsewhere, 0 in swing), and how softly each leg may extend (1 = exactly: on the ground; less
    in swing, see ik.soft_reach). The reach share also holds over the first LIFT_REACH and the
    last LANDING_REACH share of each swing: the foot must be reached as it lifts off and lands."""
    F = len(times)
    feet = _stance_feet(plan, stance, swing, times)
    heel_down = np.zeros((F, 2), bool)
    ball_down = np.zeros((F, 2), bool)
    ground_reach = np.zeros((F, 2))
    soft = np.ones((F, 2))
    # swing from footprint k (just left) towards k + 2: both feet's swing frames in one call
    idx = [np.searchsorted(swing.first, k[~ground]) for k, ground, _ in feet]
    if len(idx[0]) + len(idx[1]):
        t_foot, t_toe = swing.transforms(np.concatenate(idx), np.concatenate([times[~g] for _, g, _ in feet]))
        parts = (slice(0, len(idx[0])), slice(len(idx[0]), None))
        for (_, ground, (foot, toe)), part in zip(feet, parts):
            foot[~ground], toe[~ground] = t_foot[part], t_toe[part]
    for s_idx, (k, ground, _) in enumerate(feet):
        flying = ~ground
        ground_soon = ground.copy()
        # the step the leg stands on, or swings into: level ground or not
        landed = np.where(ground, k, np.minimum(k + 2, len(plan) - 1))
        level = level_steps(plan, np.maximum(landed - 1, 0), landed)
        if flying.any():
            i = idx[s_idx]
            tau = (times[flying] - swing.t0[i]) / (swing.t1[i] - swing.t0[i])
            # easing fades in after lift-off and out again before the landing reach
            landing = (tau - 1.0 + LANDING_EASE) / (LANDING_EASE - LANDING_REACH)
            ease = smoothstep(tau / 0.2) * (1.0 - smoothstep(landing))
            soft[flying, s_idx] = 1.0 - (1.0 - SWING_SOFT) * ease
            ground_soon[flying] = (tau >= 1.0 - LANDING_REACH) | (tau <= LIFT_REACH)
        heel_down[:, s_idx] = ground & (times <= plan.heel_off[k])
        ball_down[:, s_idx] = ground & (times >= plan.foot_flat[k])
        share = np.where(level, GROUND_REACH, GROUND_REACH_CLIMBING)
        ground_reach[:, s_idx] = np.where(ground_soon, share, 0.0)
    return [f[2] for f in feet], heel_down, ball_down, ground_reach, soft


def _stance_feet(plan: Plan, stance: StanceModel, swing: SwingModel, times):
    """Each foot's footprint at every frame (the one most recently landed on; the standing one
    until the first strike), whether the foot is on it, and its stance (foot, toe) transforms
    (copies of those the swing's re-fits keep: the swing frames are filled in), both feet's
    found in one call."""
    ks = []
    for s_idx in (0, 1):
        own = np.nonzero(plan.side == s_idx)[0]
        j = np.clip(np.searchsorted(plan.heel_strike[own], times, side="right") - 1, 0, len(own) - 1)
        ks.append(own[j])
    k, both = np.concatenate(ks), np.concatenate([times, times])
    t_foot, t_toe = swing.kept(
        ("stance", times.tobytes()), lambda: stance.transforms(k, stance.angle(k, both))
    )
    F = len(times)
    return [
        (k, times <= plan.toe_off[k], (t_foot[part].copy(), t_toe[part].copy()))
        for k, part in zip(ks, (slice(0, F), slice(F, None)))
    ]


def _reach_drop(hips, ankles, legs, fps, ground_reach):
    """How far (m, per frame) the pelvis must come down so the legs on (or landing on) the
    ground reach their ankles within `ground_reach` ((F, 2) shares of the reach, 0 where the leg
    swings: it eases instead); smoothed (a widened,
    blurred envelope that never undercuts the need) so the fix cannot pop."""
    need = np.zeros(len(hips))
    for s_idx, leg in enumerate(legs):
        d = hips[:, s_idx] - ankles[:, s_idx]
        room = (ground_reach[:, s_idx] * leg.reach) ** 2 - np.sum(d[:, :2] ** 2, axis=1)
        drop = d[:, 2] - np.sqrt(np.maximum(room, 0.0))
        need = np.maximum(need, np.where(ground_reach[:, s_idx] > 0, drop, 0.0))
    need = np.maximum(need, 0.0)
    if not need.any():
        return need
    w = max(1, int(round(0.08 * fps)))
    padded = np.pad(need, w, mode="edge")
    env = np.max(np.lib.stride_tricks.sliding_window_view(padded, 2 * w + 1), axis=1)
    kernel = np.hanning(2 * w + 3)[1:-1]
    kernel /= kernel.sum()
    smooth = np.convolve(np.pad(env, w, mode="edge"), kernel, mode="valid")
    return np.maximum(smooth, need)
