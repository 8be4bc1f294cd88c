"""What the pre-bake self-check (solvers/quality/checks.py) costs on every Generate: each check's
CPU time as a share of synthesising the same walk (Walker Human, 15 m with a 90° turn, flat
and on stairs), best of several runs, measured in one process.

    python bench/bench_self_check.py
"""

import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "solvers")]
from rigs import RIGS  # noqa: E402
from test_properties import route, terrain  # noqa: E402

from walker.solvers import Engine, WalkRequest, WalkSettings  # noqa: E402
from walker.solvers.quality import checks  # noqa: E402


def best(run, repeat=7) -> float:
    """The least process CPU time (s) of `repeat` runs."""
    times = []
    for _ in range(repeat):
        t = time.process_time()
        run()
        times.append(time.process_time() - t)
    return min(times)


def shares(kind: str, rig) -> str:
    """One scene's line: each check's time as a share of the synthesis."""
    ground = terrain(kind, 0.5)
    request = WalkRequest(route(15.0, 90.0), ground, rig, WalkSettings(speed=1.33))
    motion = Engine().synthesize(request)
    synthesis = best(lambda: Engine().synthesize(request), 3)
    parts = {
        "sinking": lambda: checks.sinking(motion, ground),
        "sliding": lambda: checks.sliding(motion, ground),
        "jumping": lambda: checks.jumping(motion),
        "stretching": lambda: checks.stretching(motion),
        "bending": lambda: checks.bending(motion),
        "crossing": lambda: checks.crossing(motion),
        "all": lambda: checks.check_walk(motion, ground),
    }
    cost = ", ".join(f"{name} {best(run) / synthesis:.1%}" for name, run in parts.items())
    return f"{kind}: {motion.plan.steps} steps, {motion.frames} frames; of the synthesis: {cost}"


def main():
    rig = RIGS["walker_human"]()
    for kind in ("flat", "stairs_up"):
        print(shares(kind, rig))


if __name__ == "__main__":
    main()
