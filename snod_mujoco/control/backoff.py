"""How long a robot may back off from humans in a row: the speed law's backing off is a dodge,
not a retreat (docs/design.md, "Two knobs left off": measured, and off by default).

The speed law (`control.speed.speed_factor`) lets a robot reverse when no forward speed keeps
a human out of the intimate zone. Against a human who keeps walking at it, backing at the
human's pace keeps the gap and looks safe at every period, so the robot can retreat for the
rest of the run in front of a person it could have let by, or stepped aside from: a group
walking head-on, a person coming out of the door it wants, one walking down its lane in a
corridor. So each robot has a budget: it may back off for at most `reverse_time` [s] in a
row (counted in control periods); once that is spent it does not back off again until the
same time has been paid back, one second per second of not backing (a robot that backs off
now and then, a period at a time, pays back as it goes). While it rests from backing off the
speed law picks among the forward speeds alone, standing included, and the opinion steers it
aside. Backing away from walls (`speed.wall_cap`) is not counted and not limited.
"""

from __future__ import annotations


class BackOffBudget:
    """Each robot's backing-off time [s] spent in a row, and whether it rests from backing.

    Args:
        n: the number of robots.
        limit: the longest backing off in a row [s] (`SpeedParams.reverse_time`; 0: no
            limit).
        dt: the control period [s].
    """

    def __init__(self, n: int, limit: float, dt: float) -> None:
        self.limit, self.dt = float(limit), float(dt)
        self.spent = [0.0] * n  # [s]
        self.resting = [False] * n

    def allowed(self, i: int) -> bool:
        """May robot i back off from a human this period?"""
        return not self.resting[i]

    def record(self, i: int, backed: bool) -> None:
        """Robot i backed off from a human this period (True) or not."""
        if self.limit <= 0.0:
            return
        if backed:
            self.spent[i] += self.dt
            # The tolerance keeps a limit that is a whole number of periods whole.
            if self.spent[i] >= self.limit - 1e-9:
                self.resting[i] = True
        else:
            spent = self.spent[i] - self.dt
            self.spent[i] = spent if spent > 1e-9 else 0.0
            if self.spent[i] == 0.0:
                self.resting[i] = False
