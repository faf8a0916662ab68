"""Parameters of the robot, gait, arm, obstacle and simulation: frozen dataclasses in SI units.

Every numeric field declares its valid range once, through :func:`bounded`; the shared
``__post_init__`` of :class:`Params` checks all of them at construction and raises a
``ValueError`` that names the dataclass and the field. Units are in the field names
(``_m``, ``_s``, ``_kg``, ``_n``, ``_hz``) or, where a name cannot carry them, the docstring.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any


def bounded(
    default: Any,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    doc: str = "",
) -> Any:
    """A dataclass field whose value must lie in the given (open or closed) bounds."""
    return dataclasses.field(default=default, metadata={"gt": gt, "ge": ge, "lt": lt, "le": le, "doc": doc})


def _check_value(owner: str, name: str, value: Any, meta: dict[str, Any]) -> None:
    values = value if isinstance(value, tuple) else (value,)
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{owner}.{name} must be a number, got {value!r}")
        if not math.isfinite(v):
            raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
        for key, ok, word in (
            ("gt", lambda a, b: a > b, ">"),
            ("ge", lambda a, b: a >= b, ">="),
            ("lt", lambda a, b: a < b, "<"),
            ("le", lambda a, b: a <= b, "<="),
        ):
            bound = meta.get(key)
            if bound is not None and not ok(v, bound):
                raise ValueError(f"{owner}.{name} must be {word} {bound}, got {value!r}")


@dataclasses.dataclass(frozen=True)
class Params:
    """Base of all parameter sets: validates every :func:`bounded` field at construction."""

    def __post_init__(self) -> None:
        owner = type(self).__name__
        for f in dataclasses.fields(self):
            if "doc" in f.metadata:  # declared with bounded()
                _check_value(owner, f.name, getattr(self, f.name), f.metadata)

    def replace(self, **changes: Any):
        """A copy with some fields changed (validated again); unknown names raise TypeError."""
        return dataclasses.replace(self, **changes)


@dataclasses.dataclass(frozen=True)
class PushParams(Params):
    """The arm-force stopping controller of the paper's section 4, as run in its section 5."""

    f_max_n: float = bounded(15.0, gt=0, doc="f_max: the arm force reached when the front surface would reach the obstacle (eq. 20) [N]")
    front_surface_m: float = bounded(0.20, gt=0, doc="l_r: distance from the COG to the robot's front surface (eq. 20) [m]")
    contact_threshold_n: float = bounded(1.5, gt=0, doc="estimated push force above which the hand is taken to touch an obstacle [N]")
    obstacle_motion_threshold_m: float = bounded(0.01, gt=0, doc="hand travel beyond the contact point that shows the obstacle gives way [m]")
    observer_time_constant_s: float = bounded(0.01, gt=0, doc="low-pass time constant of the reaction-force observer [s]")
    use_arm_force: bool = True
    """False: the arm stays compliant after contact and only the walking trajectory changes to stop."""


@dataclasses.dataclass(frozen=True)
class Residual(Params):
    """Corrections to the analytic controller; the defaults leave it exactly as the paper has it."""

    k_arm_scale: float = bounded(1.0, ge=0, doc="factor on eq. 20's k_arm (dimensionless, never negative)")
    l_stop_shift_m: float = bounded(0.0, doc="shift added to eq. 29's l_stop [m]")


@dataclasses.dataclass(frozen=True)
class GaitParams(Params):
    """Steady LIPM walking (section 3) with a start from standing and a stop, as planned by gait.WalkPlan."""

    stride_m: float = bounded(0.1, gt=0, doc="distance between successive footholds of steady walking [m]")
    step_period_s: float = bounded(1.0, gt=0, doc="T: duration of one single-support step; also of the stop step [s]")
    cog_height_m: float = bounded(0.55, gt=0, doc="z_b: constant COG height above the ankle joint axis (eq. 10) [m]")
    swing_height_m: float = bounded(0.03, gt=0, doc="peak lift of the swing foot's ankle above its height on the floor [m]")
    stand_time_s: float = bounded(2.0, gt=0, doc="time of the first lift-off (the paper starts walking at 2 s); the start's ZMP shift ends it [s]")
    start_shift_s: float = bounded(0.5, gt=0, doc="duration of the ZMP shift, feet together, that sets the COG moving before the first lift-off [s]")
    ankle_height_m: float = bounded(0.055, ge=0, doc="height of the ankle joint axis above the floor when the sole is flat [m]")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.start_shift_s > self.stand_time_s:
            raise ValueError(
                f"GaitParams.start_shift_s must be <= stand_time_s ({self.stand_time_s!r}), got {self.start_shift_s!r}: "
                "the ZMP shift happens while standing"
            )


SCENARIO_KINDS = ("wall", "sliding", "viscous")
"""Obstacle kinds a scenario can draw ("none" is for walking without an obstacle, never drawn)."""


@dataclasses.dataclass(frozen=True)
class ScenarioRanges(Params):
    """Where scenarios are drawn from: the obstacle kind's weights and (low, high) ranges.

    The defaults suit the 35.6 kg robot whose arm pushes with at most f_max = 15 N: a sliding box
    gives way only where its Coulomb friction ``friction * mass * g`` is below the push, so in
    these ranges only the lighter, slipperier boxes move. Widen a range (heavier, stickier boxes,
    later contact) with :meth:`replace` for a harder set; every value is drawn uniformly.
    """

    wall_weight: float = bounded(1.0, ge=0, doc="relative probability of a fixed wall")
    sliding_weight: float = bounded(1.0, ge=0, doc="relative probability of a box sliding with Coulomb friction")
    viscous_weight: float = bounded(1.0, ge=0, doc="relative probability of a box with viscous resistance")
    mass_range_kg: tuple[float, float] = bounded((1.0, 20.0), gt=0, doc="(low, high) mass of a movable box [kg]")
    friction_range: tuple[float, float] = bounded((0.05, 0.6), ge=0, doc="(low, high) Coulomb friction coefficient of a box on the floor (dimensionless)")
    damping_range_n_s_m: tuple[float, float] = bounded((5.0, 80.0), ge=0, doc="(low, high) viscous resistance of a box [N s/m]")
    contact_phase_range: tuple[float, float] = bounded((0.0, 1.0), ge=0, le=1, doc="(low, high) fraction of the step period elapsed when the hand touches")

    def __post_init__(self) -> None:
        ranges = [f.name for f in dataclasses.fields(self) if isinstance(f.default, tuple)]
        for name in ranges:
            value = getattr(self, name)
            if not isinstance(value, tuple) or len(value) != 2:
                raise ValueError(f"ScenarioRanges.{name} must be a (low, high) tuple, got {value!r}")
        super().__post_init__()
        for name in ranges:
            low, high = getattr(self, name)
            if low > high:
                raise ValueError(f"ScenarioRanges.{name} must have low <= high, got {(low, high)!r}")
        if sum(self.kind_weights.values()) == 0:
            raise ValueError("ScenarioRanges: at least one of wall_weight, sliding_weight, viscous_weight must be > 0")

    @property
    def kind_weights(self) -> dict[str, float]:
        """Sampling weight of each of :data:`SCENARIO_KINDS`, in that order (not normalised)."""
        return dict(zip(SCENARIO_KINDS, (self.wall_weight, self.sliding_weight, self.viscous_weight)))
