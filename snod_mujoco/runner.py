"""`snod run` end to end: resolve the scenario, run it, write metrics and the recording.

Everything that can be rejected (scenario, flags, output paths) is validated before any file is
opened, so bad input leaves nothing behind. The exit status says the outcome: 0 SUCCESS,
`FAILURE_STATUS` (3) when the run finished and its outcome is FAILURE.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from snod_mujoco.errors import InputError, OutputError
from snod_mujoco.expect import check
from snod_mujoco.limits import check_seed, run_periods
from snod_mujoco.outputs import OutputSet, output_path_problem
from snod_mujoco.scenario import load_scenario, scenario_notes
from snod_mujoco.sim import run
from snod_mujoco.sim.metrics import TABLE_LEGEND, summary_table

RUNS_DIR = Path("runs")
FAILURE_STATUS = 3  # the run finished, its outcome is FAILURE: distinct from errors (1, 2)


def _video_size(value: str) -> tuple[int, int]:
    width, sep, height = value.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit()):
        raise InputError("snod run", "--video-size", f"{value!r} is not WIDTHxHEIGHT, e.g. 640x480")
    return int(width), int(height)


def _output_path(flag: str, value: str, suffix: str) -> Path:
    problem = output_path_problem(value, suffix)
    if problem is not None:
        raise InputError(value or "snod run", flag, problem)
    return Path(value)


def run_from_cli(args: argparse.Namespace) -> int:
    """Run `snod run` with parsed arguments; returns the exit status."""
    scenario = load_scenario(args.scenario)
    controller = args.controller or scenario.controller
    seed = scenario.seed if args.seed is None else check_seed(args.seed, "snod run", "--seed")
    if args.duration is not None:  # a whole number of control periods, within limits
        ph = scenario.physics
        run_periods(args.duration, ph.control_period, ph.substeps, "snod run", "--duration")
    metrics_path = None
    if args.metrics is not None:
        metrics_path = _output_path("--metrics", args.metrics, ".json")
    if args.no_record and args.save is not None:
        raise InputError("snod run", "--save", "cannot be combined with --no-record")
    save = None
    if not args.no_record:
        default = RUNS_DIR / f"{scenario.name}_{controller}_seed{seed}.rrd"
        save = _output_path("--save", str(default) if args.save is None else args.save, ".rrd")
    for note in scenario_notes(scenario):
        print(f"note: {note}", file=sys.stderr)
    observers = []
    video = getattr(args, "video", None)
    if video:
        from snod_mujoco.video import VideoObserver, video_problem  # rendering: only for a video

        size = _video_size(args.video_size)
        problem = video_problem(video)
        if problem is not None:
            raise InputError(video, "--video", problem)

    # Every output goes to a temporary file, renamed into place only when all are complete
    # (outputs.OutputSet): a failed or interrupted run leaves earlier files as they were.
    try:
        with OutputSet() as outs:
            if video:
                try:
                    observers.append(VideoObserver(outs.reserve(video, "--video"), size=size))
                except InputError as err:
                    raise InputError(video, "--video", err.what) from None
            result = run(scenario, controller=controller, seed=seed, duration=args.duration,
                         save=save, observers=observers, outputs=outs,
                         verify_recording=True)  # fmt: skip
            if metrics_path is not None:
                outs.write_json(metrics_path, "--metrics", result.metrics)
    except InputError as err:
        if err.field == "path":  # the recording's path is what --save named
            raise InputError(err.file, "--save", err.what) from None
        if err.field == "video":
            raise InputError(err.file, "--video", err.what) from None
        raise
    except OutputError as err:
        if err.field == "path":
            raise OutputError(err.file, "--save", err.what) from None
        raise
    print(summary_table(result.metrics))
    print(TABLE_LEGEND)
    noise = scenario.controller_params.noise
    print(f"seed:    {seed}" + (f" (opinion noise {noise:g})" if noise > 0 else
          " (changes nothing here: controller_params.noise = 0)"))  # fmt: skip
    expectation = scenario.expect.get(controller)
    # Only a run of the scenario as shipped can be held to what its file says it shows.
    if expectation is not None and args.duration is None and seed == scenario.seed:
        problems = check(result.metrics, expectation)
        verdict = "as the scenario file says" if not problems else "; ".join(problems)
        print(f"expect:  {'ok' if not problems else 'NOT MET'} ({verdict})")
    if metrics_path is not None:
        print(f"metrics: {metrics_path}")
    for obs in observers:
        print(f"video:   {video} ({obs.frames} frames, {obs.size[0]}x{obs.size[1]})")
    if save is not None:
        print(f"replay:  rerun {save}    (no display: rerun --serve-web {save})")
    return 0 if result.metrics["success"] else FAILURE_STATUS
