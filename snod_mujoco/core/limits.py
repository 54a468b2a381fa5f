"""Hard caps on what one run may ask for, so that every accepted scenario is a run that ends.

A run costs about (control periods) x (robots x movers) in Python and (physics steps) in
MuJoCo; the caps bound each factor, and with them memory (the metrics history and the
recording grow by one row per period). The largest accepted run (16 robots, 64 humans,
3600 s) takes about 7 minutes on one core and records about 1 GB (28 kB per control period);
any run stops cleanly on SIGINT / SIGTERM (`snod_mujoco.io.interrupt`). Each cap is checked
where the value is read (`scenario/load.py`, `humans/scripts.py`, `sim.Episode`, `cli/run.py`,
`campaign/spec.py` and `campaign/variants.py`, the `snod campaign` and `snod map` commands)
with the usual one-line `InputError`.

| cap | value | what it bounds |
|---|---|---|
| `MAX_DURATION` | 3600 s | simulated time of one run |
| `MAX_PERIODS` | 36000 | control periods of one run (duration / control_period) |
| `MAX_PHYSICS_STEPS` | 3600000 | physics steps of one run (duration / timestep) |
| `MAX_RK4_STEPS` | 100 | opinion RK4 steps per control period, ceil(control_period / ode_dt) |
| `MAX_ROBOTS`, `MAX_HUMANS` | 16, 64 | `[[robots]]`, `[[humans]]` entries |
| `MAX_POINTS` | 1000 | a human's `waypoints` or `turns` |
| `MAX_COORDINATE` | 10000 m | any position, in x and y (`|x|`, `|y|`) |
| `MAX_TIME` | 1e6 s | a human's `delay` and turn times |
| `MAX_SEED` | 2^63 - 1 | the opinion-noise seed (>= 0; stored as int64 in campaign results) |
| `MAX_FILE_BYTES` | 4 MiB | a scenario or campaign file |
| `MAX_SAMPLES` | 100000 | a campaign's `samples` (its task list is built up front) |
| `MAX_VARIANTS` | 1000 | a campaign's variants after sweep expansion (counted before it) |
| `MAX_EPISODES` | 10^6 | a campaign's samples x variants (its rows are summarised in memory) |
| `MAX_WORKERS` | 1024 | `--workers` of `snod campaign` and `snod map` |
| `MAX_MAP_GRID`, `MAX_MAP_STEPS` | 2000 per axis, 10^6 | `snod map`: grid points, RK4 steps |
| `MAX_CONNECT_TIMEOUT` | 3600 s | `--connect-timeout` of `snod campaign` and `snod map` (Ray) |
"""

from __future__ import annotations

import math
import numbers

from snod_mujoco.core.errors import InputError

MAX_DURATION = 3600.0  # [s]
MAX_PERIODS = 36_000
MAX_PHYSICS_STEPS = 3_600_000
MAX_RK4_STEPS = 100
MAX_ROBOTS = 16
MAX_HUMANS = 64
MAX_POINTS = 1000
MAX_COORDINATE = 1e4  # [m]
MAX_TIME = 1e6  # [s]
MAX_SEED = 2**63 - 1
MAX_FILE_BYTES = 4 * 2**20
MAX_SAMPLES = 100_000
MAX_VARIANTS = 1000
MAX_EPISODES = 1_000_000
MAX_WORKERS = 1024
MAX_MAP_GRID = 2000  # points along each axis of `snod map`
MAX_MAP_STEPS = 1_000_000
MAX_CONNECT_TIMEOUT = 3600.0  # [s]: reaching a Ray cluster (`parallel.cluster.probe`)
# Relative tolerance of "a whole number of control periods" (7.3 s / 0.1 s = 72.99999999999999).
_WHOLE = 1e-9


def run_periods(
    duration: object, control_period: float, substeps: int, file: str, field: str
) -> int:
    """The number of control periods of a run of `duration` [s]; InputError (naming `file` and
    `field`) unless it is a finite number of whole control periods, at least one, within the
    caps. `substeps`: physics steps per period."""
    if isinstance(duration, bool) or not isinstance(duration, int | float):
        raise InputError(file, field, f"expected a number, got {type(duration).__name__}")
    try:
        duration = float(duration)
    except OverflowError:
        raise InputError(file, field, "is too large a number") from None
    if not math.isfinite(duration) or duration <= 0:
        raise InputError(file, field, f"{duration!r} must be a finite number > 0 [s]")
    if duration > MAX_DURATION:
        raise InputError(file, field, f"{duration:g} s is out of range: at most {MAX_DURATION:g} s")
    ratio = duration / control_period
    n = round(ratio)
    if n < 1:
        raise InputError(
            file, field, f"{duration:g} s is shorter than one control period ({control_period:g} s)"
        )
    if abs(ratio - n) > _WHOLE * ratio:
        lo, hi = math.floor(ratio), math.floor(ratio) + 1
        nearest = " or ".join(f"{k * control_period:g}" for k in (lo, hi) if k >= 1)
        raise InputError(
            file,
            field,
            f"{duration:g} s is not a whole number of control periods "
            f"({control_period:g} s): use {nearest}",
        )
    if n > MAX_PERIODS:
        raise InputError(
            file,
            field,
            f"{duration:g} s is {n} control periods (at most "
            f"{MAX_PERIODS}): shorten it or lengthen the control period",
        )
    if n * substeps > MAX_PHYSICS_STEPS:
        raise InputError(
            file,
            field,
            f"{duration:g} s is {n * substeps} physics steps (at most "
            f"{MAX_PHYSICS_STEPS}): shorten it or lengthen the timestep",
        )
    return n


def rk4_steps(control_period: float, ode_dt: float) -> int:
    """Opinion RK4 steps per control period, as the opinion controllers take them."""
    return max(1, math.ceil(control_period / ode_dt - 1e-9))


def check_rk4_steps(control_period: float, ode_dt: float, file: str, field: str) -> None:
    """InputError unless a control period of `control_period` [s] takes at most MAX_RK4_STEPS
    RK4 steps of at most `ode_dt` [s]."""
    n = rk4_steps(control_period, ode_dt)
    if n > MAX_RK4_STEPS:
        raise InputError(
            file,
            field,
            f"{ode_dt:g} s gives {n} RK4 steps per control period "
            f"({control_period:g} s; at most {MAX_RK4_STEPS})",
        )


def check_seed(seed: object, file: str, field: str) -> int:
    """The seed as an int; InputError unless it is an integer in [0, MAX_SEED]."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise InputError(file, field, f"expected an integer, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed <= MAX_SEED:
        shown = str(seed) if abs(seed).bit_length() <= 80 else f"a {seed.bit_length()}-bit integer"
        raise InputError(file, field, f"{shown} is out of range: must be in [0, 2^63 - 1]")
    return seed
