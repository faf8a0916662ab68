"""Scenarios: which obstacle the robot meets, how heavy, sticky and damped it is, and when it is touched.

A :class:`Scenario` is what ``LipmPushEnv.reset`` draws with :func:`sample_scenario` from
:class:`~lipm_push_env.envs.scenarios.ScenarioRanges`, and what ``reset(options=...)`` pins key by key
through :func:`pin_scenario`. Its five fields are the reset options' keys:

================  ==========================================================================
key               meaning
================  ==========================================================================
obstacle_kind     "wall" (fixed), "sliding" (Coulomb friction) or "viscous" (damped) box, or
                  "board" (a plate on a spring); in v3 also "door", "person", "sticking_box",
                  "padded_wall" (:data:`UNIT_KINDS`, whose parameters are the units' own)
obstacle_mass_kg  mass of a movable box [kg], > 0
friction          Coulomb friction coefficient of a box on the floor, >= 0
damping_n_s_m     viscous resistance of a box [N s/m], >= 0
contact_phase     fraction of the step period elapsed when the hand touches, in [0, 1]
                  (the environment sets it through the obstacle's initial distance)
stiffness_n_m     spring of a board [N/m], > 0
================  ==========================================================================

Every scenario carries all six; which of them act is :func:`obstacle_params`' to say from the
kind (a wall ignores mass, friction, damping and stiffness; a board ignores all but its
stiffness). Carrying them all keeps pinning, sampling and the evaluation's stratification the
same for every kind.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from lipm_push_env.core.params import ObstacleParams, Params, RangeParams, bounded

UNIT_KINDS = ("door", "person", "sticking_box", "padded_wall")
"""The obstacle kinds of ``LipmPush-v3`` beside v0-v2's, each one unit of
:data:`lipm_push_env.sim.obstacles.KINDS` (named here so that this module needs no MuJoCo):
their parameters are drawn from the units' own ranges and pinned by the reset option
``obstacle_params``, not by this module's fields."""
V2_KINDS = ("wall", "sliding", "viscous", "board")
"""The obstacle kinds of v0-v2 (v0 draws the first three), each set by this module's fields."""
SCENARIO_KINDS = (*V2_KINDS, *UNIT_KINDS)
"""Obstacle kinds a scenario can draw ("none" is for walking without an obstacle, never drawn)."""


@dataclasses.dataclass(frozen=True)
class ScenarioRanges(RangeParams):
    """Where scenarios are drawn from: the obstacle kind's weights and (low, high) ranges.

    The robot weighs 35.6 kg and its arms push with at most f_max = 15 N: a sliding box gives
    way only where its Coulomb friction ``friction * mass * g`` is below the push, so only the
    lighter, slipperier boxes move. The default ranges are wide on purpose (boxes up to 40 kg,
    friction up to 0.8, viscous resistance up to 200 N s/m, any contact phase): over narrower
    ones (mass 1-20 kg, friction 0.05-0.6, damping 5-80 N s/m) the paper's controller succeeded
    in nearly every episode, leaving a residual policy nothing to learn. Its failures are the
    stiff viscous boxes, which give way but resist more the faster they are pushed, so that
    walking on against a constant force (eqs. 31-32) runs the robot into them. Every value is
    drawn uniformly; :meth:`~lipm_push_env.core.params.Params.replace` narrows or widens a range.

    The board (``board_weight``: 0 by default and in ``LipmPush-v0``, 1 in ``LipmPush-v1``) is the
    paper's bending aluminium board: a plate on a spring. Its stiffness is drawn from
    ``stiffness_range_n_m``: the paper's board bent visibly under a push of 5-10 N, i.e. by a few
    millimetres to a few centimetres, which is 300-3000 N/m.

    The kinds of :data:`UNIT_KINDS` (a door, a person, a sticking box, a padded wall; weights 0
    but in ``LipmPush-v3``) take none of these ranges: their parameters are the units' own
    (:mod:`lipm_push_env.sim.obstacles`, which argues their ranges). Adding them with weight 0
    leaves every older draw as it was: the kind is drawn by inverse CDF, and zero weights after
    the old kinds leave the old kinds' intervals where they were.
    """

    wall_weight: float = bounded(1.0, ge=0, doc="relative probability of a fixed wall")
    sliding_weight: float = bounded(1.0, ge=0, doc="relative probability of a box sliding with Coulomb friction")
    viscous_weight: float = bounded(1.0, ge=0, doc="relative probability of a box with viscous resistance")
    board_weight: float = bounded(0.0, ge=0, doc="relative probability of a board on a spring (its stiffness is drawn only where this is > 0)")
    mass_range_kg: tuple[float, float] = bounded((1.0, 40.0), gt=0, doc="(low, high) mass of a movable box [kg]")
    friction_range: tuple[float, float] = bounded((0.05, 0.8), ge=0, doc="(low, high) Coulomb friction coefficient of a box on the floor (dimensionless)")
    damping_range_n_s_m: tuple[float, float] = bounded((5.0, 200.0), ge=0, doc="(low, high) viscous resistance of a box [N s/m]")
    contact_phase_range: tuple[float, float] = bounded((0.0, 1.0), ge=0, le=1, doc="(low, high) fraction of the step period elapsed when the hand touches")
    stiffness_range_n_m: tuple[float, float] = bounded((300.0, 3000.0), gt=0, doc="(low, high) spring of a board [N/m]")
    door_weight: float = bounded(0.0, ge=0, doc="relative probability of a hinged door with a closer and maybe a latch")
    person_weight: float = bounded(0.0, ge=0, doc="relative probability of a person")
    sticking_box_weight: float = bounded(0.0, ge=0, doc="relative probability of a box with static friction above kinetic")
    padded_wall_weight: float = bounded(0.0, ge=0, doc="relative probability of a wall behind a compliant pad")

    def __post_init__(self) -> None:
        super().__post_init__()
        if sum(self.kind_weights.values()) == 0:
            names = ", ".join(f"{kind}_weight" for kind in SCENARIO_KINDS)
            raise ValueError(f"ScenarioRanges: at least one of {names} must be > 0")

    @property
    def kind_weights(self) -> dict[str, float]:
        """Sampling weight of each of :data:`SCENARIO_KINDS`, in that order (not normalised)."""
        return {kind: getattr(self, f"{kind}_weight") for kind in SCENARIO_KINDS}

    @property
    def unit_kinds(self) -> tuple[str, ...]:
        """The kinds of :data:`UNIT_KINDS` of positive weight."""
        return tuple(kind for kind in UNIT_KINDS if getattr(self, f"{kind}_weight") > 0)


OBSTACLE_KINDS = SCENARIO_KINDS
"""The obstacle kinds a scenario can have."""

__all__ = [
    "GAIT_COMMAND_KEYS", "OBSTACLE_KINDS", "SCENARIO_KINDS", "UNIT_KINDS", "V2_KINDS", "GaitCommand", "GaitCommandRanges", "Scenario", "ScenarioRanges",
    "obstacle_params", "pin_gait_command", "pin_scenario", "sample_gait_command", "sample_scenario",
]

BOARD_MASS_KG = 2.0
"""Moving (modal) mass of a board: about a quarter of a 1 m x 0.8 m aluminium sheet 3 mm thick,
the share of a plate's mass that takes part in its first bending mode [kg]."""
BOARD_DAMPING_RATIO = 0.2
"""A board's damping as a fraction of critical: a bare plate rings (a few percent), its mounting
and the hand on it dissipate more [dimensionless]."""


@dataclasses.dataclass(frozen=True)
class Scenario(Params):
    """One obstacle encounter; the field names are the keys of ``reset(options=...)``."""

    obstacle_kind: str = "wall"
    """One of :data:`OBSTACLE_KINDS`."""
    obstacle_mass_kg: float = bounded(5.0, gt=0, doc="mass of a movable box [kg]")
    friction: float = bounded(0.3, ge=0, doc="Coulomb friction coefficient of a box on the floor (dimensionless)")
    damping_n_s_m: float = bounded(20.0, ge=0, doc="viscous resistance of a box [N s/m]")
    contact_phase: float = bounded(0.5, ge=0, le=1, doc="fraction of the step period elapsed when the hand touches")
    stiffness_n_m: float = bounded(1000.0, gt=0, doc="spring of a board [N/m]")

    def __post_init__(self) -> None:
        if self.obstacle_kind not in OBSTACLE_KINDS:
            raise ValueError(f"Scenario.obstacle_kind must be one of {OBSTACLE_KINDS}, got {self.obstacle_kind!r}")
        super().__post_init__()

    def as_options(self) -> dict[str, Any]:
        """The scenario as ``reset(options=...)`` takes it."""
        return dataclasses.asdict(self)


SCENARIO_KEYS = tuple(f.name for f in dataclasses.fields(Scenario))
"""The keys of :meth:`Scenario.as_options`, in field order."""


def sample_scenario(rng: np.random.Generator, ranges: ScenarioRanges) -> Scenario:
    """A scenario drawn from ``ranges``: the kind by its weights, each number uniformly in its range.

    Every call draws the kind and the four numbers in the same order, whatever the kind, so one
    generator gives the same sequence of numbers for every set of weights; where ``ranges`` can
    draw a board (``board_weight > 0``) a board's stiffness is drawn last, again whatever the kind.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if not isinstance(ranges, ScenarioRanges):
        raise ValueError(f"ranges must be a ScenarioRanges, got {type(ranges).__name__}")
    weights = np.array(list(ranges.kind_weights.values()))
    kind = OBSTACLE_KINDS[int(rng.choice(len(OBSTACLE_KINDS), p=weights / weights.sum()))]
    mass, friction, damping, phase = (
        float(rng.uniform(*r))
        for r in (ranges.mass_range_kg, ranges.friction_range, ranges.damping_range_n_s_m, ranges.contact_phase_range)
    )
    scenario = Scenario(kind, mass, friction, damping, phase)
    if ranges.board_weight > 0:
        scenario = dataclasses.replace(scenario, stiffness_n_m=float(rng.uniform(*ranges.stiffness_range_n_m)))
    return scenario


def pin_scenario(scenario: Scenario, options: Mapping[str, Any] | None) -> Scenario:
    """``scenario`` with the keys given in ``options`` pinned to their values (``reset(options=...)``).

    Unknown keys, a kind outside :data:`OBSTACLE_KINDS` and numbers outside their physical range
    raise ValueError naming the key, the value and what is allowed. ``None`` or an empty mapping
    leaves the scenario as it is.
    """
    if options is None:
        return scenario
    if not isinstance(options, Mapping):
        raise ValueError(f"scenario options must be a mapping of {SCENARIO_KEYS}, got {type(options).__name__}")
    unknown = sorted(set(options) - set(SCENARIO_KEYS), key=str)
    if unknown:
        raise ValueError(f"unknown scenario option(s) {unknown}; the options are {SCENARIO_KEYS}")
    pinned = {}
    for key, value in options.items():
        if key != "obstacle_kind":
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"scenario option {key} must be a number, got {value!r}")
            value = float(value)
        pinned[key] = value
    return dataclasses.replace(scenario, **pinned)


def obstacle_params(scenario: Scenario, face_x_m: float) -> ObstacleParams:
    """The obstacle of a scenario with its rear face at ``face_x_m``.

    A wall is locked (mass, friction and damping do not act); a sliding box has its mass and
    Coulomb friction and no damping; a viscous box its mass and damping and no Coulomb friction;
    a board is a plate of :data:`BOARD_MASS_KG` on the scenario's spring, damped at
    :data:`BOARD_DAMPING_RATIO` of critical. A kind of :data:`UNIT_KINDS` is an obstacle unit of
    its own: the biped's obstacle is then of kind "none".
    """
    kind = scenario.obstacle_kind
    if kind in UNIT_KINDS:
        return ObstacleParams(kind="none")
    if kind == "board":
        k = scenario.stiffness_n_m
        return ObstacleParams(
            kind=kind, x_m=face_x_m, mass_kg=BOARD_MASS_KG, friction=0.0, stiffness_n_per_m=k,
            damping_n_s_per_m=2.0 * BOARD_DAMPING_RATIO * math.sqrt(k * BOARD_MASS_KG),
        )
    return ObstacleParams(
        kind=kind,
        x_m=face_x_m,
        mass_kg=scenario.obstacle_mass_kg,
        friction=scenario.friction if kind == "sliding" else 0.0,
        damping_n_s_per_m=scenario.damping_n_s_m if kind == "viscous" else 0.0,
    )


# ---------------------------------------------------------------- the commanded gait

STRIDE_LIMITS_M = (0.06, 0.14)
"""The strides a gait command may ask for [m]: the paper's 0.1 m +-40%. Over 10 steps of
``lipm-push walk`` at every T of 0.6-1.4 s, the ZMP stays at least 63 mm inside the support up to
0.14 m and the COG tracks within 1.5 mm; at 0.16 m the margin falls to 51 mm, at 0.18 m to 13 mm
and at 0.20 m the ZMP reaches the sole's edge (T = 0.7, 1.0, 1.1 s and longer)."""
STEP_PERIOD_LIMITS_S = (0.7, 1.3)
"""The step periods T a gait command may ask for [s]: the paper's 1.0 s +-30%. At T = 0.5 s the
biped falls from a stride of 0.12 m on; at 0.6 s it walks, with the COG tracking error twice that
of T = 1.0 s at the longest stride (1.5 vs 0.8 mm) and a ZMP margin of 63 mm; from 0.7 s on the
error stays under 1.1 mm and the margin above 66 mm up to 0.14 m. The leg servos are not the limit
(their peak torque is at most a quarter of the motors' over the whole range); the slow end is the
episode's: at T = 1.3 s and 0.06 m the robot walks at 0.046 m/s, and slower walking leaves the
obstacle less to resist and the time limit less to walk on in."""


def _command_field(default: float, limits: tuple[float, float], doc: str):
    return bounded(default, ge=limits[0], le=limits[1], doc=doc)


@dataclasses.dataclass(frozen=True)
class GaitCommand(Params):
    """The gait an episode walks at: stride and step period, the reset options of the same names.

    The walking plan (:class:`~lipm_push_env.control.gait.WalkPlan`) follows them from standing,
    so the orbit's speed, its orbital energy at contact (eq. 13) and with them the time the stop
    decision has before the front surface would reach the obstacle all change with the command.
    """

    stride_m: float = _command_field(0.1, STRIDE_LIMITS_M, "distance between successive footholds of steady walking [m]")
    step_period_s: float = _command_field(1.0, STEP_PERIOD_LIMITS_S, "T: duration of one single-support step [s]")

    def as_options(self) -> dict[str, Any]:
        """The command as ``reset(options=...)`` takes it."""
        return dataclasses.asdict(self)


GAIT_COMMAND_KEYS = tuple(f.name for f in dataclasses.fields(GaitCommand))
"""The reset options of a gait command, in field order."""


@dataclasses.dataclass(frozen=True)
class GaitCommandRanges(RangeParams):
    """Where an episode's gait command is drawn from (uniformly, the stride first): by default the
    whole of :data:`STRIDE_LIMITS_M` and :data:`STEP_PERIOD_LIMITS_S`, which argue the limits; a
    range can be narrowed inside them, or pinned to one value (low == high)."""

    stride_range_m: tuple[float, float] = _command_field(STRIDE_LIMITS_M, STRIDE_LIMITS_M, "(low, high) commanded stride [m]")
    step_period_range_s: tuple[float, float] = _command_field(STEP_PERIOD_LIMITS_S, STEP_PERIOD_LIMITS_S, "(low, high) commanded step period T [s]")


def sample_gait_command(rng: np.random.Generator, ranges: GaitCommandRanges) -> GaitCommand:
    """A command drawn from ``ranges``: the stride, then the step period, each uniformly."""
    if not isinstance(ranges, GaitCommandRanges):
        raise ValueError(f"ranges must be a GaitCommandRanges, got {type(ranges).__name__}")
    return GaitCommand(float(rng.uniform(*ranges.stride_range_m)), float(rng.uniform(*ranges.step_period_range_s)))


def pin_gait_command(command: GaitCommand, options: Mapping[str, Any]) -> GaitCommand:
    """``command`` with the :data:`GAIT_COMMAND_KEYS` given in ``options`` pinned (others ignored);
    a value that is not a finite number inside its limits raises ValueError naming the key."""
    pinned = {}
    for key in GAIT_COMMAND_KEYS:
        if key in options:
            value = options[key]
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"reset option {key} must be a number, got {value!r}")
            pinned[key] = float(value)
    try:
        return dataclasses.replace(command, **pinned) if pinned else command
    except ValueError as error:
        raise ValueError(f"reset option {str(error).removeprefix('GaitCommand.')}") from None
