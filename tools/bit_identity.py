"""Hash every shipped scenario under every controller: metrics and histories.

The remodel check of issue 21: run it before and after a change that must not change
behaviour, and compare the two files (`--check BEFORE.json` prints every difference and exits
1 on any). Metrics are hashed without their wall-clock fields and provenance; histories are
the t / positions / z / u_s / u arrays of `RunResult`, hashed byte for byte (dtype and shape
included). Navground peers run too when navground is installed.

    python tools/bit_identity.py --out /tmp/before.json
    python tools/bit_identity.py --check /tmp/before.json
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import numpy as np

# Fields that change from run to run (wall time) or with the checkout (provenance).
VOLATILE = {"wall_time", "real_time_factor", "provenance", "versions"}


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [_clean(v) for v in obj]
    return obj


def _digest(arr) -> str:
    a = np.ascontiguousarray(np.asarray(arr))
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()[:16]


def _controllers() -> list[str]:
    try:
        from snod_mujoco.control import controller_names
    except ImportError:  # after the remodel the registry may live elsewhere
        from snod_mujoco.agents.robots import controller_names  # type: ignore
    names = list(controller_names())
    try:
        import navground  # noqa: F401

        names += ["navground_hl", "navground_orca", "navground_hrvo"]
    except ImportError:
        pass
    return names


def table() -> dict[str, dict]:
    from snod_mujoco.scenario.load import load_scenario, scenario_names

    out: dict[str, dict] = {}
    for scen in scenario_names():
        for ctrl in _controllers():
            key = f"{scen}/{ctrl}"
            if ctrl.startswith("navground_"):
                from snod_mujoco.baselines.navground import simulate
                from snod_mujoco.core.errors import InputError

                try:
                    res = simulate(load_scenario(scen), ctrl)
                except InputError as err:  # a world the peers do not support
                    out[key] = {"refused": str(err).split(": ", 1)[1]}
                    continue
            else:
                from snod_mujoco.sim import run

                res = run(load_scenario(scen), controller=ctrl)
            row = {
                "metrics": hashlib.sha256(
                    json.dumps(_clean(res.metrics), sort_keys=True).encode()
                ).hexdigest()[:16]
            }
            for name in ("t", "positions", "z", "us", "u", "robots", "humans", "commands"):
                if getattr(res, name, None) is not None:
                    row[name] = _digest(getattr(res, name))
            row["metrics_json"] = _clean(res.metrics)
            out[key] = row
            print(key, {k: v for k, v in row.items() if k != "metrics_json"}, flush=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the table here")
    ap.add_argument("--check", help="compare with this earlier table; exit 1 on a difference")
    args = ap.parse_args()
    now = table()
    if args.out:
        with open(args.out, "w") as f:
            json.dump(now, f, indent=1, sort_keys=True)
    if args.check:
        with open(args.check) as f:
            before = json.load(f)
        bad = 0
        for key in sorted(set(before) | set(now)):
            a, b = before.get(key), now.get(key)
            if a is None or b is None:
                print(f"{key}: only in {'after' if a is None else 'before'}")
                bad += 1
                continue
            for field in sorted(set(a) | set(b)):
                if field != "metrics_json" and a.get(field) != b.get(field):
                    print(f"{key}: {field} differs")
                    bad += 1
            if a.get("metrics") != b.get("metrics") and "metrics_json" in a and "metrics_json" in b:
                ma, mb = a["metrics_json"], b["metrics_json"]
                for f in sorted(set(ma) | set(mb)):
                    if ma.get(f) != mb.get(f):
                        print(f"  {key}: metrics[{f!r}]: {ma.get(f)!r} -> {mb.get(f)!r}"[:300])
        print(f"{len(now)} runs, {bad} differences")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
