"""Running many independent tasks: local processes or Ray, retries, progress (campaigns, maps).

    from snod_mujoco.parallel import Retry, check_pool, open_pool
    with open_pool("ray", workers=4, address="head:6379") as pool:   # reached before any write
        pool.run(run_task, tasks, sink, Retry(attempts=2, errors=True, record=True))

`loop` (the one loop over local processes or Ray: `open_pool`, `Pool.run`, `Retry`),
`cluster` (starting or joining Ray: `ray_session`, `probe`, `CONNECT_TIMEOUT`), `progress`
(the progress line on stderr: `Progress`, `terminal_progress`). The runners (`campaign.run`,
`maps.run`) build their tasks and sinks; this package knows neither. Imports nothing of the
rest of the package but `core` and `core.limits`; ray when used.
"""

from snod_mujoco.core.lazy import lazy_exports

# Each public name and the submodule that defines it, imported on first use (PEP 562): the
# `snod` parser imports `cluster` for its defaults without the process-pool machinery.
_EXPORTS = {
    "BACKENDS": "loop",
    "START_METHOD": "loop",
    "Pool": "loop",
    "Retry": "loop",
    "check_pool": "loop",
    "open_pool": "loop",
    "CONNECT_TIMEOUT": "cluster",
    "check_timeout": "cluster",
    "probe": "cluster",
    "ray_session": "cluster",
    "start_ray": "cluster",
    "Progress": "progress",
    "terminal_progress": "progress",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)


__all__ = [
    "BACKENDS",
    "CONNECT_TIMEOUT",
    "START_METHOD",
    "Pool",
    "Progress",
    "Retry",
    "check_pool",
    "check_timeout",
    "open_pool",
    "probe",
    "ray_session",
    "start_ray",
    "terminal_progress",
]
