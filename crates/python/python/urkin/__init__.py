"""urkin: kinematics and motion planning of UR/TM-type 6-DOF arms on NumPy arrays.

The analytic core of urkin (FK, all eight IK branches in fixed slots with statuses, det J and
singularity margins, Algorithms 1 and 2) and its planner, compiled from Rust. SI units
throughout: metres, radians, seconds. Every method is vectorised over leading dimensions and
releases the GIL for the work. See ``docs/python.md`` in the repository.

>>> import numpy as np, urkin
>>> robot = urkin.Robot.preset("ur5e")
>>> T = robot.fk([0.3, -1.2, 1.4, -0.9, 1.1, 0.2])
>>> solutions = robot.ik(T)
>>> int(solutions.valid.sum())
8
"""

from ._urkin import (
    BRANCH_LABELS,
    BRANCH_SIGNS,
    MARGIN_FAMILIES,
    STATUS_NAMES,
    IkSolutions,
    Plan,
    Robot,
    Selection,
    __version__,
    plan,
    presets,
)

__all__ = [
    "BRANCH_LABELS",
    "BRANCH_SIGNS",
    "MARGIN_FAMILIES",
    "STATUS_NAMES",
    "IkSolutions",
    "Plan",
    "Robot",
    "Selection",
    "__version__",
    "plan",
    "presets",
]
