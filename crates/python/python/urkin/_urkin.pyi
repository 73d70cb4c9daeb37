"""Type stubs of urkin's compiled module. Units: metres, radians, seconds.

Shapes use ``...`` for any number of leading dimensions, which every result keeps.
"""

import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]

STATUS_NAMES: Tuple[str, ...]
"""Slot status names by code: ``STATUS_NAMES[IkSolutions.status]`` ("valid" is 0)."""
BRANCH_LABELS: Tuple[str, ...]
"""The branch slot ``i`` always holds, e.g. ``"shoulder left, wrist up, elbow up"``."""
BRANCH_SIGNS: Tuple[str, ...]
"""The same branches as signs, e.g. ``"q1+ q5+ q3+"``."""
MARGIN_FAMILIES: Tuple[str, str, str]
"""The order of ``Robot.margins``' last axis: ``("wrist", "elbow", "shoulder")``."""
__version__: str

def presets() -> list[str]:
    """The preset names ``Robot.preset`` takes (UR3 to UR30, Techman, AUBO, ``ur5-paper``)."""

class IkSolutions:
    """The eight IK slots of each pose; arrays have the poses' leading shape."""

    q: F64
    """(..., 8, 6) rad; NaN where a slot's angles are undetermined."""
    status: npt.NDArray[np.uint8]
    """(..., 8) codes into ``STATUS_NAMES``."""
    valid: npt.NDArray[np.bool_]
    """(..., 8) whether each slot is a usable solution."""
    duplicate_of: npt.NDArray[np.int8]
    """(..., 8) the lowest slot each coincides with, or -1."""
    reachable: npt.NDArray[np.bool_]
    """(...) whether q1 has a real solution."""
    @property
    def status_names(self) -> npt.NDArray[np.str_]:
        """(..., 8) ``STATUS_NAMES[status]``."""
    @property
    def labels(self) -> Tuple[str, ...]:
        """``BRANCH_LABELS``: slot ``i`` holds the same branch for every pose."""

class Selection:
    """What Algorithm 1 or 2 chose for each pose; arrays have the poses' leading shape."""

    algorithm: str
    """``"alg1"`` or ``"alg2"``."""
    found: npt.NDArray[np.bool_]
    """(...) whether a solution was found."""
    slot: npt.NDArray[np.int8]
    """(...) the chosen slot, or -1."""
    q: F64
    """(..., 6) rad, placed relative to ``prev``; NaN where none was found."""
    distance: F64
    """(...) rad: Algorithm 1's weighted distance (eq 47), Algorithm 2's eq 48; NaN if none."""
    angles_computed: npt.NDArray[np.int32]
    """(...) angle values computed to make the choice."""
    trace: npt.NDArray[np.uint8]
    """(..., L) Algorithm 2's states (1, 5, 6, 3, 24) in order, 0-padded; L = 0 for Algorithm 1."""
    states_visited: npt.NDArray[np.int32]
    """(...) the length of each trace."""

class Plan:
    """A timed trajectory at the controller rate, from rest to rest."""

    t: F64
    """(N,) s."""
    q: F64
    """(N, 6) rad."""
    qd: F64
    """(N, 6) rad/s."""
    qdd: F64
    """(N, 6) rad/s^2."""
    tcp: F64
    """(N, 4, 4) m, TCP in the world frame."""
    slot: npt.NDArray[np.int8]
    """(N,) IK slot of each sample."""
    period: float
    """Controller period, s."""
    report: Dict[str, Any]
    """The plan report, as ``urkin plan --json`` prints it."""
    robot: "Robot"
    """The robot planned for, with the path's tool."""

class Robot:
    """A UR/TM-type robot model (DH lengths in m, limits in rad and rad/s, base and tool frames).

    Methods take arrays with any leading dimensions; lists, integer and float32 arrays are
    converted to float64, non-contiguous arrays read through their strides. NaN, infinities,
    wrong shapes and non-rigid matrices raise ``ValueError`` naming the item; non-numeric
    dtypes raise ``TypeError``.
    """

    @staticmethod
    def preset(name: str) -> "Robot":
        """A preset by name, e.g. ``"ur5e"``; ``presets()`` lists them."""
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> "Robot":
        """A TOML model or UR ``default_kinematics.yaml`` (nominal or calibrated)."""
    @property
    def name(self) -> str: ...
    @property
    def geometry(self) -> str:
        """``"ur-type-dh"`` or ``"calibrated-chain"``."""
    @property
    def dh(self) -> Dict[str, float]:
        """``d1, a2, a3, d4, d5, d6`` in m."""
    @property
    def limits(self) -> Dict[str, F64]:
        """``lower``, ``upper`` (6,) rad and ``max_velocity`` (6,) rad/s."""
    @property
    def joint_names(self) -> Tuple[str, ...]: ...
    @property
    def joint_map(self) -> Dict[str, F64]:
        """``signs`` (6,) and ``offsets`` (6,) rad: DH angle = signs * q + offsets."""
    @property
    def tool(self) -> F64:
        """Flange to TCP, (4, 4), m."""
    @property
    def base(self) -> F64:
        """World to base, (4, 4), m."""
    @property
    def characteristic_length(self) -> float:
        """``|a2| + |a3| + |d5|``, m."""
    def with_tool(self, tool: ArrayLike) -> "Robot":
        """A copy with flange-to-TCP ``tool``: (4, 4) matrix or ``[x, y, z, rx, ry, rz]``."""
    def with_base(self, base: ArrayLike) -> "Robot":
        """A copy with world-to-base ``base``: (4, 4) matrix or ``[x, y, z, rx, ry, rz]``."""
    def fk(self, q: ArrayLike) -> F64:
        """Joint angles (..., 6) rad -> TCP poses (..., 4, 4), m."""
    def ik(self, T: ArrayLike, profile: str = "default") -> IkSolutions:
        """TCP poses (..., 4, 4), m -> the eight slots; profile ``"default"`` or ``"paper"``."""
    def algorithm1(
        self,
        T: ArrayLike,
        prev: ArrayLike,
        weights: Optional[ArrayLike] = None,
        profile: str = "default",
    ) -> Selection:
        """Least weighted joint motion from ``prev`` (..., 6) or (6,) over the valid slots."""
    def algorithm2(self, T: ArrayLike, prev: ArrayLike, profile: str = "default") -> Selection:
        """The paper's state machine led by ``prev`` (..., 6) or (6,)."""
    def margins(self, q: ArrayLike) -> F64:
        """(..., 6) rad -> (..., 3) wrist, elbow, shoulder margins in [0, 1]."""
    def det_j(self, q: ArrayLike) -> F64:
        """(..., 6) rad -> (...) det J, m^3."""
    def sigma_min(self, q: ArrayLike) -> F64:
        """(..., 6) rad -> (...) smallest singular value of the scaled Jacobian."""
    def slot_of(self, q: ArrayLike) -> npt.NDArray[np.int8]:
        """(..., 6) rad -> (...) the slot (branch) each configuration lies on."""

def plan(
    path: Union[str, "os.PathLike[str]", Dict[str, Any]],
    strategy: Optional[str] = None,
    rate: Optional[float] = None,
    allow_jumps: bool = False,
) -> Plan:
    """Plans a path file (or a dict of its keys); ``strategy`` and ``rate`` (Hz) override it."""
