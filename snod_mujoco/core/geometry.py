"""Planar angle conventions shared by every module: counter-clockwise positive, [rad]."""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

_A = TypeVar("_A", float, np.ndarray)
_TWO_PI = 2.0 * math.pi


def wrap_angle(angle: _A) -> _A:
    """Wrap an angle (a float or an array) to [-pi, pi) [rad].

    Plain operators, so a float stays a float (the controller calls this per robot per step)
    and an array is wrapped elementwise.
    """
    return (angle + math.pi) % _TWO_PI - math.pi
