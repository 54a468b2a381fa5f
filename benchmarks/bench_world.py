"""Where a control period's time goes: each part of the closed loop as a share of bare physics.

    python benchmarks/bench_world.py [SCENARIO ...] [--controller NAME] [--repeats N]

Runs `sim.Episode.run` (default: `sharp_turn` and `team_agree` under S-NOD) with a timer around
each part of a control period, and bare physics on the same model (the run's wheel commands and
human poses replayed through `mj_step`, as in `bench_closed_loop.py`), in the same process. For
each part it prints the time per control period [us] and that time as a percentage of bare
physics: the sensors (MuJoCo sensordata -> readings), the perception (readings -> observations,
the fields the controller reads), the controller, actuation ((v, omega) ->
data.ctrl), stepping minus `mj_step` itself (human poses, the coarse-stepping test, contact
onsets, the health check), the observers (metrics, history) and the rest of `Episode.step`.
The timers add about 0.1 us each; the fastest repeat of each is kept.
"""

from __future__ import annotations

import argparse
import gc
import time
from collections.abc import Callable

import mujoco
from bench_closed_loop import CommandLog, bare_physics

from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode, HistoryObserver, MetricsObserver
from snod_mujoco.world import stepping

PARTS = (
    "sensors",
    "perception",
    "controller",
    "actuation",
    "stepping",
    "observers",
    "rest of the loop",
)


def timed(totals: dict[str, float], part: str, f: Callable) -> Callable:
    """f, adding its wall time to totals[part]."""
    clock = time.perf_counter

    def wrapper(*args, **kwargs):
        t0 = clock()
        try:
            return f(*args, **kwargs)
        finally:
            totals[part] += clock() - t0

    return wrapper


def breakdown(name: str, controller: str, repeats: int) -> None:
    sc = load_scenario(name)
    log = CommandLog()
    Episode(sc, controller).run(observers=[log])
    bare = min(bare_physics(sc, log.commands)[0][0] for _ in range(repeats))
    best: dict[str, float] | None = None
    for _ in range(repeats):
        episode = Episode(sc, controller)
        totals = dict.fromkeys((*PARTS, "mj_step", "total"), 0.0)
        episode.sensors.read = timed(totals, "sensors", episode.sensors.read)
        episode.perception.perceive = timed(totals, "perception", episode.perception.perceive)
        episode.controller.step = timed(totals, "controller", episode.controller.step)
        episode.actuation.write = timed(totals, "actuation", episode.actuation.write)
        episode.stepper.step = timed(totals, "stepping", episode.stepper.step)
        episode.stepper.check_finite = timed(totals, "stepping", episode.stepper.check_finite)
        _OBSERVER_TOTALS[0] = totals  # the observers Episode.run makes report here
        stepping.mujoco = _Timed(totals)  # mj_step inside stepping, timed apart
        gc.disable()
        t0 = time.perf_counter()
        episode.run()
        totals["total"] = time.perf_counter() - t0
        gc.enable()
        stepping.mujoco = mujoco
        totals["stepping"] -= totals["mj_step"]
        totals["rest of the loop"] = totals["total"] - sum(totals[p] for p in PARTS[:-1]) - totals[
            "mj_step"]  # fmt: skip
        if best is None or totals["total"] < best["total"]:
            best = totals
    assert best is not None
    periods = round(sc.duration / sc.physics.control_period)
    print(f"\n{name} / {controller}: {len(sc.robots)} robots, {len(sc.humans)} humans, "
          f"{periods} control periods of {sc.physics.substeps} physics steps; "
          f"fastest of {repeats}")  # fmt: skip
    print(f"  bare physics (replay)   {bare / periods * 1e6:8.1f} us/period   100.0 %")
    print(f"  mj_step in the loop     {best['mj_step'] / periods * 1e6:8.1f} us/period "
          f"{100 * best['mj_step'] / bare:7.1f} %")  # fmt: skip
    for part in PARTS:
        print(f"  {part:22s}  {best[part] / periods * 1e6:8.1f} us/period "
              f"{100 * best[part] / bare:7.1f} %")  # fmt: skip
    print(f"  closed loop / bare      {best['total'] / bare:8.3f}x  (timers included)")


# Episode.run builds its own metrics and history observers: their classes are timed once, into
# the totals of the repeat under way.
_OBSERVER_TOTALS: list[dict[str, float]] = [{"observers": 0.0}]


def _time_observers() -> None:
    for cls in (MetricsObserver, HistoryObserver):
        step = cls.step

        def wrapper(self, episode, info, _step=step) -> None:
            t0 = time.perf_counter()
            _step(self, episode, info)
            _OBSERVER_TOTALS[0]["observers"] += time.perf_counter() - t0

        cls.step = wrapper  # type: ignore[method-assign]


class _Timed:
    """Stands in for the `mujoco` module inside `world.stepping`, timing `mj_step`."""

    def __init__(self, totals: dict[str, float]) -> None:
        self._totals = totals

    def __getattr__(self, name: str):
        return getattr(mujoco, name)

    def mj_step(self, m, d, nstep: int = 1) -> None:
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=nstep)
        self._totals["mj_step"] += time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["sharp_turn", "team_agree"])
    ap.add_argument("--controller", default="snod")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    _time_observers()
    for name in args.scenarios:
        breakdown(name, args.controller, args.repeats)


if __name__ == "__main__":
    main()
