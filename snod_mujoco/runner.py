"""`snod run` end to end: resolve the scenario, run it, write metrics and the recording.

Everything that can be rejected (scenario, flags, output paths) is validated before any file is
opened, so bad input leaves nothing behind.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from snod_mujoco.errors import InputError
from snod_mujoco.expect import check
from snod_mujoco.outputs import output_path_problem, write_json_atomic
from snod_mujoco.scenario import load_scenario
from snod_mujoco.sim import run
from snod_mujoco.sim.metrics import summary_table

RUNS_DIR = Path("runs")


def _output_path(flag: str, value: str, suffix: str) -> Path:
    problem = output_path_problem(value, suffix)
    if problem is not None:
        raise InputError(value, flag, problem)
    return Path(value)


def run_from_cli(args: argparse.Namespace) -> int:
    """Run `snod run` with parsed arguments; returns the exit status."""
    scenario = load_scenario(args.scenario)
    controller = args.controller or scenario.controller
    seed = scenario.seed if args.seed is None else args.seed
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError("snod run", "--duration", f"{args.duration!r} must be > 0")
    metrics_path = _output_path("--metrics", args.metrics, ".json") if args.metrics else None
    if args.no_record and args.save:
        raise InputError("snod run", "--save", "cannot be combined with --no-record")
    save = None
    if not args.no_record:
        default = RUNS_DIR / f"{scenario.name}_{controller}_seed{seed}.rrd"
        save = _output_path("--save", args.save or str(default), ".rrd")

    try:
        result = run(scenario, controller=controller, seed=seed, duration=args.duration, save=save)
    except InputError as err:
        if err.field == "path":  # the recording's path is what --save named
            raise InputError(err.file, "--save", err.what) from None
        raise
    if metrics_path is not None:
        write_json_atomic(metrics_path, result.metrics)
    print(summary_table(result.metrics))
    expectation = scenario.expect.get(controller)
    # Only a run of the scenario as shipped can be held to what its file says it shows.
    if expectation is not None and args.duration is None and seed == scenario.seed:
        problems = check(result.metrics, expectation)
        verdict = "as the scenario file says" if not problems else "; ".join(problems)
        print(f"expect:  {'ok' if not problems else 'NOT MET'} ({verdict})")
    if metrics_path is not None:
        print(f"metrics: {metrics_path}")
    if save is not None:
        print(f"replay:  rerun {save}")
    return 0
