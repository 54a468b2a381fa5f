"""The two kinds of failure a user sees, each with a message that says where.

`InputError` is bad input (a scenario file, a CLI argument): the CLI prints it as one line
`error: <file>: <field>: <what is wrong>` and exits with status 2. `SimulationError` is a
numerical failure during a run (NaN, a MuJoCo warning): it names the simulated time and the
robot, so a wrong result is never silent.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input, located by file and field."""

    def __init__(self, file: str, field: str, what: str) -> None:
        self.file = str(file)
        self.field = field
        self.what = what
        super().__init__(f"{self.file}: {field}: {what}")


class SimulationError(RuntimeError):
    """A run that cannot go on: numerical blow-up or a MuJoCo warning.

    Args:
        time: simulated time of the failure [s].
        robot: name of the robot concerned ("" when the failure is not tied to one).
        what: what went wrong.
    """

    def __init__(self, time: float, robot: str, what: str) -> None:
        self.time = float(time)
        self.robot = robot
        self.what = what
        where = f"t={self.time:.3f} s" + (f", {robot}" if robot else "")
        super().__init__(f"{where}: {what}")
