"""Generate Walk and Plan Footprints."""

import bpy
from bpy.props import BoolProperty

from ..walker_addon import ids, pipeline
from ..walker_addon.output import ownership
from ..walker_addon.output.bake import replace_question
from ..walker_addon.props import active_armature, set_status
from ..walker_addon.ui import overlay
from .base import WalkerOperator


class _ShowsStatus:
    def failed(self, context, message):
        set_status(active_armature(context).walker, message, error=True)


class _AsksToReplace:
    """Bakes into a new action: asks first when the armature plays the user's action (one Walker
    did not make, edited since, a copy, or shared with another object: output.ownership)."""

    replace_action: BoolProperty(
        name="Replace Action",
        default=False,
        description="The armature plays an action of yours (not made by Walker, edited, copied "
        "or shared): keep it (as a fake user) and bake the walk into a new action",
    )

    def invoke(self, context, event):
        with ownership.read_once():  # the bake's own check does not read the keys again
            question = replace_question(active_armature(context))
            if question and not self.replace_action:
                self.replace_action = True
                return context.window_manager.invoke_confirm(
                    self, event, title="Keep Your Action?", message=question, confirm_text="Bake New Action"
                )
            return self.execute(context)


class WALKER_OT_generate(_AsksToReplace, _ShowsStatus, WalkerOperator, bpy.types.Operator):
    """Generate the walk along the route and bake it as the armature's action"""

    bl_idname = ids.GENERATE
    bl_label = "Generate Walk"

    def run(self, context):
        obj = active_armature(context)
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            motion, action = pipeline.generate_walk(
                context.scene,
                obj,
                replace_action=self.replace_action,
                progress=lambda f: wm.progress_update(int(100 * f)),
            )
        finally:
            wm.progress_end()
        self.report({"INFO"}, f"Walk baked to '{action.name}': {obj.walker.status}")
        return {"FINISHED"}


class WALKER_OT_plan(_ShowsStatus, WalkerOperator, bpy.types.Operator):
    """Plan the footprints along the route without baking: step count, duration, unwalkable spots"""

    bl_idname = ids.PLAN_FOOTPRINTS
    bl_label = "Plan Footprints"
    bl_options = {"REGISTER"}

    def run(self, context):
        obj = active_armature(context)
        plan = pipeline.plan_walk(context.scene, obj, obj.walker.frame_start)
        overlay.show_plan(obj, plan)
        if plan.problems:
            text = "; ".join(p.message for p in plan.problems)
            set_status(obj.walker, f"Unwalkable: {text}", error=True)
            self.report({"WARNING"}, obj.walker.status)
            return {"FINISHED"}
        set_status(obj.walker, f"{plan.steps} steps, {plan.duration:.1f} s")
        self.report({"INFO"}, f"Planned {obj.walker.status}")
        return {"FINISHED"}


class WALKER_OT_make_cycle(_AsksToReplace, _ShowsStatus, WalkerOperator, bpy.types.Operator):
    """Bake a seamless in-place walk cycle at the Cycle Speed, for game engines' locomotion: the
    last frame is the first, contacts are marked; the walk action is kept"""

    bl_idname = ids.MAKE_CYCLE
    bl_label = "Make Cycle"

    def run(self, context):
        obj = active_armature(context)
        made, action = pipeline.generate_cycle(context.scene, obj, replace_action=self.replace_action)
        self.report({"INFO"}, f"Cycle baked to '{action.name}': {obj.walker.status}")
        return {"FINISHED"}


CLASSES = (WALKER_OT_generate, WALKER_OT_plan, WALKER_OT_make_cycle)
