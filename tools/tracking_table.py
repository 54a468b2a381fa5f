"""The sensed perception's tracking against the ground truth on the shipped scenarios.

    python tools/tracking_table.py [SCENARIO ...] [--controller NAME]

Runs each shipped scenario (default: all) under its controller (default: S-NOD) with
`[perception] type = "sensed"` and prints, as a Markdown table, the metrics' `aggregate.tracking`
(sim/tracking_audit.py): position and velocity RMSE of the tracks matched to the true humans,
track breaks, the delay from a human's first visibility to its confirmed track (mean and max),
missed humans, the share of false tracks, and the time from first sight to the first decision.
"""

from __future__ import annotations

import argparse
import dataclasses

from snod_mujoco.perception.sensed import SensedParams
from snod_mujoco.scenario.load import load_scenario, scenario_names
from snod_mujoco.sim import Episode


def _f(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=None)
    ap.add_argument("--controller", default="snod")
    args = ap.parse_args()
    names = args.scenarios or [n for n in scenario_names() if n != "empty"]
    print(
        "| scenario | position RMSE [m] | velocity RMSE [m/s] | breaks | confirm delay mean / "
        "max [s] | missed | false tracks | first sight to decision [s] |"
    )
    print("|---|--:|--:|--:|--:|--:|--:|--:|")
    for name in names:
        scenario = dataclasses.replace(load_scenario(name), perception=SensedParams())
        tr = Episode(scenario, args.controller).run().metrics["aggregate"]["tracking"]
        delay = f"{_f(tr['confirm_delay_mean'], 2)} / {_f(tr['confirm_delay_max'], 2)}"
        print(
            f"| {name} | {_f(tr['position_rmse'])} | {_f(tr['velocity_rmse'])} | "
            f"{tr['track_breaks']} | {delay} | {tr['missed']} | "
            f"{_f(tr['false_track_share'], 2)} | {_f(tr['sight_to_decision'], 1)} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
