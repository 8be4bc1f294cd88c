"""The engine's stages and caches: a setting re-runs exactly its stage (the settings table's
`stage` column) and every later one, and what is re-used equals a fresh synthesis; inputs are
never mistaken for others (the caches hold them); planned and edited plans flag the same stair
edges."""

import numpy as np
import pytest
from rigs import RIGS
from scenes import SCENES, straight

from walker.presets.loader import STAGES as TABLE_STAGES
from walker.presets.loader import parameters
from walker.solvers import (
    STAGES,
    Engine,
    Flat,
    Stairs,
    WalkRequest,
    WalkSettings,
    gait_for,
    plan_from_footprints,
)

ORDER = [stage.name for stage in STAGES]


def test_the_tables_stages_are_the_engines_in_order():
    assert tuple(ORDER) == TABLE_STAGES
    assert {p.stage for p in parameters().values()} <= set(ORDER)


WALKABLE = {"speed": 1.1, "body_height": 1.6, "step_length": 0.7, "cadence": 100.0, "double_support": 0.25}


def _changed(name):
    """A value of setting `name` other than its default, inside its range (for the settings whose
    0 means "derive it", a value a person walks with)."""
    if name in WALKABLE:
        return WALKABLE[name]
    p = parameters()[name]
    value = p.default + 0.2 * (p.max - p.min)
    return value if value <= p.max else p.default - 0.2 * (p.max - p.min)


@pytest.fixture(scope="module")
def primed():
    """An engine that has walked the default stairs-up scene, and that request."""
    rig = RIGS["walker_human"]()
    path, terrain = SCENES["stairs_up"]
    engine = Engine()
    request = WalkRequest(path, terrain, rig)
    return engine, request, engine.synthesize(request)


@pytest.mark.parametrize("name", list(parameters()))
def test_a_setting_re_runs_its_stage_and_the_later_ones_only(primed, name):
    engine, request, default = primed
    changed = WalkRequest(request.path, request.terrain, request.rig, WalkSettings(**{name: _changed(name)}))
    before = dict(engine.stats)
    cached = engine.synthesize(changed)
    first = ORDER.index(parameters()[name].stage)
    ran = {stage: engine.stats[stage] - before[stage] for stage in ORDER}
    assert ran == {stage: int(i >= first) for i, stage in enumerate(ORDER)}
    fresh = Engine().synthesize(changed)
    assert np.array_equal(cached.transforms, fresh.transforms)  # nothing stale was re-used
    engine.synthesize(request)  # back to the default for the next setting


def test_new_terrains_are_never_taken_for_freed_ones():
    """Terrains made in a helper are freed after each call; a cache keyed on id() took later
    ones for the first (3 plans computed for 40 heights, the feet up to 3 m off)."""
    engine, path, rig = Engine(), straight(3.0), RIGS["walker_human"]()

    def start_height(h):
        terrain = Flat(h)
        return engine.plan(WalkRequest(path, terrain, rig)).position[0, 2]

    heights = [0.1 * i for i in range(40)]
    assert np.allclose([start_height(h) for h in heights], heights)
    assert engine.stats["plan"] == len(heights)


@pytest.mark.parametrize("rise", [0.17, -0.17])
@pytest.mark.parametrize("rig_name", sorted(RIGS))
def test_planned_and_edited_plans_flag_the_same_stair_edges(rise, rig_name):
    rig = RIGS[rig_name]()
    path = straight(8.0)
    terrain = Stairs(rise, 0.28, 8, start=(2.5, 0.0), base=0.0 if rise > 0 else 1.36)
    plan = Engine().plan(WalkRequest(path, terrain, rig))
    edited = plan_from_footprints(
        path, terrain, gait_for(WalkSettings(), rig), rig, plan.side, plan.position[:, :2], plan.heading
    )
    assert plan.crosses_edge.any()
    assert np.array_equal(edited.crosses_edge, plan.crosses_edge)
    assert np.allclose(edited.heel_strike, plan.heel_strike) and np.allclose(edited.toe_off, plan.toe_off)


@pytest.mark.parametrize("name", ["speed", "cadence", "double_support", "step_width", "toe_out"])
def test_a_gait_change_re_plans_over_the_same_survey_only_if_it_still_serves(primed, name):
    """The terrain survey is most of a plan's cost: speed, cadence and double support re-plan
    over the last one; step width and toe-out move the feet's lanes and survey again. Either
    way the plan equals a fresh one."""
    engine, request, _ = primed
    engine.synthesize(request)
    before = engine.plan(request).survey
    changed = WalkRequest(request.path, request.terrain, request.rig, WalkSettings(**{name: _changed(name)}))
    plan = engine.plan(changed)
    assert (plan.survey is before) == (name not in ("step_width", "toe_out"))
    fresh = Engine().plan(changed)
    assert np.array_equal(plan.position, fresh.position) and np.array_equal(plan.toe_off, fresh.toe_off)
    engine.synthesize(request)


@pytest.mark.parametrize("name, kept", [("clearance", True), ("swing_knee", False)])
def test_a_clearance_change_re_fits_the_swings_on_the_last_fits_rows(primed, name, kept):
    engine, request, _ = primed
    first = engine.synthesize(request).transforms.copy()
    rows = engine._caches["swing"].result.swing_fit[1].rows
    changed = WalkRequest(request.path, request.terrain, request.rig, WalkSettings(**{name: _changed(name)}))
    cached = engine.synthesize(changed)
    assert (engine._caches["swing"].result.swing_fit[1].rows is rows) == kept
    fresh = Engine().synthesize(changed)
    assert np.array_equal(cached.transforms, fresh.transforms)
    back = engine.synthesize(request).transforms  # re-fitted again on what the first fit kept
    assert not np.array_equal(cached.transforms, back) and np.array_equal(back, first)
