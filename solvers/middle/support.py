"""The support stage (paper §5.1 and §5.2): what the stance legs decide, step by step.

Stage 1 of §5.1 estimates the stance feet by a symmetric compass gait; §5.2 puts the pelvis
summits over the stance feet and searches each valley (eq. 3); stage 2 of §5.1 refines the
place-on and lift-off angles from the found pelvis. One more search-and-refine pass lets the
valleys see the refined feet (the compass estimate understates the push-off). Last, the contact
events move where the leg's reach needs it (the heel rises, and the foot comes flat, when the
hip has moved on).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from ..high.planner import Plan
from ..low.determinants import Determinants
from ..shared.ik import LegRest
from ..shared.skeleton import RigGeometry
from .pelvis import PelvisCurve, PelvisKeys, PelvisModel, build_keys
from .stance import StanceModel
from .valley import search_valleys, valley_problem

SEARCH_PASSES = 2


@dataclass
class Support:
    """Stance feet with their contact events, and the pelvis model through the searched
    valleys."""

    plan: Plan
    legs: tuple  # LegRest of the left and right leg
    stance: StanceModel
    model: PelvisModel
    determinants: Determinants
    keys: PelvisKeys
    valleys: np.ndarray
    valley_scores: np.ndarray


def build_support(plan: Plan, rig: RigGeometry, settings, profile) -> Support:
    """The support stage for `plan` on `rig` with the support settings of `settings`; `profile`
    is the generic pelvis displacement-time profile (eq. 4)."""
    st = settings
    legs = (LegRest.of(rig, "L"), LegRest.of(rig, "R"))

    def dets_for(keys):
        return Determinants(keys.t, keys.kind, keys.side, st.pelvic_rotation, st.pelvic_tilt)

    def pelvis(keys):
        curve = PelvisCurve(keys, profile, float(profile.f(0.0)), float(profile.f(0.5)))
        return PelvisModel(curve, dets, plan, rig.hip_center, rig.hip_offsets)

    stance = StanceModel.compass(plan, rig)
    keys = build_keys(plan, stance, rig, legs, st, dets_for)
    dets = dets_for(keys)
    weights = (st.weight_hip, st.weight_knee, st.weight_ankle)
    for _ in range(SEARCH_PASSES):
        model = pelvis(keys)
        vp = valley_problem(model, stance, rig, legs, np.radians(st.knee_stance))
        chosen, scores = search_valleys(model, vp, legs, weights)
        keys.s[vp.steps], keys.z[vp.steps] = chosen[:, 0], chosen[:, 1]
        model = pelvis(keys)
        stance = stance.refined(
            legs,
            partial(hip_of_footprint, model, plan),
            np.radians(st.ankle_place_on),
            np.radians(st.ankle_lift_off),
        )
    stance = stance.with_reach_events(legs, partial(hip_of_footprint, model, plan))
    return Support(stance.plan, legs, stance, model, dets, keys, chosen, scores)


def hip_of_footprint(model: PelvisModel, plan: Plan, k, t):
    """World hip of footprint k's leg at times t, and the pelvis rotation."""
    (pos, rot), _ = model.state(t)
    hips = model.hips(pos, rot)
    return np.take_along_axis(hips, plan.side[k][:, None, None], axis=-2)[:, 0], rot
