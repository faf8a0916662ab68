"""``LipmPush-v0`` and ``LipmPush-v1``: the Gymnasium environment of residual learning on top of the analytic controller.

One episode, in one direction: :meth:`LipmPushEnv.reset` draws a
:class:`~lipm_push_env.envs.scenarios.Scenario` and (v1) a :class:`~lipm_push_env.sim.randomize.Perturbation`
(or pins them from ``options``), restores a cached snapshot of steady walking, places the obstacle
where the hand will touch it at the scenario's contact phase and applies the perturbation; each
:meth:`LipmPushEnv.step` turns the action into a :class:`~lipm_push_env.core.params.Residual` for the
controller, runs a few control periods of the shared
:class:`~lipm_push_env.sim.simulation.Simulation` and turns what the robot measured (and, in v1, what
it sensed) into the observation, the reward terms and the outcome (:mod:`lipm_push_env.envs.outcomes`). The controller decides; the environment only
observes and scores (the observation's orbital energies, eqs. 13, 24 and 26, come from
:func:`lipm_push_env.control.controller.orbital_energies`, which knows the controller's decision).

The class docstring is the user's reference (``help(LipmPushEnv)``); its tables of arguments and
observations are built from :data:`OBSERVATIONS` and the parameter dataclasses below, so they
cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces, utils

from lipm_push_env.control.controller import RESIDUAL_SCOPES, Mode, orbital_energies
from lipm_push_env.control.gait import DOUBLE
from lipm_push_env.core.params import (
    ArmParams,
    GaitParams,
    ObstacleParams,
    Params,
    PushParams,
    RangeParams,
    Residual,
    ServoParams,
    SimParams,
    TrackingParams,
    bounded,
    params_from,
)
from lipm_push_env.robot.model import asset_path
from lipm_push_env.robot.names import CAMERA
from lipm_push_env.sim.randomize import (
    NOMINAL,
    PERTURBATION_KEYS,
    RandomizationRanges,
    draw,
    pin,
)
from lipm_push_env.sim.rendering import OffscreenRenderer, WindowRenderer
from lipm_push_env.sim.simulation import Simulation, with_sensed_estimates

from . import outcomes
from .outcomes import COLLIDED, FELL, STOPPED, TIMEOUT, OutcomeParams
from .registration import ENV_ID, ENV_ID_V1, MAX_EPISODE_STEPS, V1_KWARGS  # noqa: F401  (re-exported: the ids and the time limit)
from .scenarios import (
    SCENARIO_KEYS,
    Scenario,
    ScenarioRanges,
    obstacle_params,
    pin_scenario,
    sample_scenario,
)

START_OPTION = "start_from_standing"
"""``reset(options=...)`` key: True starts the episode standing at t = 0 instead of from the snapshot."""
RESET_OPTIONS = (*SCENARIO_KEYS, *PERTURBATION_KEYS, START_OPTION)
OBSERVATION_SETS = ("v0", "v1")

RENDER_MODES = ("human", "rgb_array", "depth_array")


# ---------------------------------------------------------------- the environment's own parameters


ACTION_MODES = ("residual", "direct")


@dataclasses.dataclass(frozen=True)
class ActionParams(RangeParams):
    """How the action in [-1, 1]^2 maps onto the residual (see ``Action Space``)."""

    k_arm_scale_max: float = bounded(2.0, gt=1, doc="a0 = +1 multiplies k_arm by this, a0 = -1 divides it by this (k_arm_scale = k_arm_scale_max ** a0)")
    l_stop_shift_max_m: float = bounded(0.05, gt=0, doc="a1 = +-1 shifts l_stop by +- this [m]")
    direct_k_arm_range_n_m: tuple[float, float] = bounded((15.0, 1500.0), gt=0, doc="action_mode='direct': (low, high) k_arm that a0 = -1 and +1 set, geometrically between: f_max reached after 1 m to 1 cm of COG travel [N/m]")
    direct_l_stop_range_m: tuple[float, float] = bounded((-0.05, 0.35), doc="action_mode='direct': (low, high) distance of each foothold after contact ahead of the COG at touch-down that a1 = -1 and +1 set, linearly between: from just behind the COG to a long step [m]")



@dataclasses.dataclass(frozen=True)
class EpisodeParams(Params):
    """Timing of an episode: the env step, where it starts, when it ends."""

    control_periods_per_step: int = bounded(5, ge=1, doc="control periods per env step (the frame skip): 5 at 50 Hz is a 10 Hz env")
    contact_step: int = bounded(2, ge=1, doc="index of the walking step during which the hand touches (0 is the first step from standing)")
    lead_in_s: float = bounded(0.5, gt=0, doc="the episode starts this long before the contact step starts (the earliest contact) [s]")
    walk_steps: int = bounded(20, ge=2, doc="walking steps of the plan; the obstacle stops the robot long before they run out")
    reset_noise_scale: float = bounded(1e-3, ge=0, doc="half-width of the uniform noise added to the robot's joint positions [rad, m] and velocities at reset")
    time_limit_steps: int = bounded(MAX_EPISODE_STEPS, ge=1, doc="env steps after which the episode is truncated (and, under the task rules, judged); the registrations' max_episode_steps")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("control_periods_per_step", "contact_step", "walk_steps", "time_limit_steps"):
            value = getattr(self, name)
            if value != int(value):
                raise ValueError(f"EpisodeParams.{name} must be a whole number, got {value!r}")
        if self.contact_step >= self.walk_steps - 1:
            raise ValueError(
                f"EpisodeParams.contact_step ({self.contact_step}) must be < walk_steps - 1 ({self.walk_steps - 1}): "
                "the contact step must be a walking step that is not the plan's last"
            )


@dataclasses.dataclass(frozen=True)
class RewardParams(Params):
    """Weights of the reward terms (see ``Rewards``)."""

    success_reward: float = bounded(10.0, ge=0, doc="terminal reward of a success (stopped or pushed through)")
    collision_penalty: float = bounded(10.0, ge=0, doc="terminal penalty when a robot geom other than the hands touches the obstacle")
    fall_penalty: float = bounded(10.0, ge=0, doc="terminal penalty of a fall")
    zmp_margin_weight: float = bounded(0.02, ge=0, doc="per-step weight of the ZMP-margin shaping term")
    zmp_margin_scale_m: float = bounded(0.05, gt=0, doc="ZMP margin that earns the full shaping term [m]")
    ctrl_cost_weight: float = bounded(0.01, ge=0, doc="per-step weight of the action-magnitude penalty |a|^2")
    gap_weight: float = bounded(10.0, ge=0, doc="weight of the terminal gap term of a stop, per metre off the target gap [1/m]")
    gap_target_m: float = bounded(0.05, ge=0, doc="target distance from the front surface to the obstacle at a stop [m]")
    stall_penalty: float = bounded(0.0, ge=0, doc="terminal penalty of a stall (stopped where that is no success: a task failure, if a safe one)")
    timeout_penalty: float = bounded(
        0.0, ge=0, doc="penalty on the step that reaches the time limit with no other outcome (no success: a task failure, if a safe one)"
    )


REWARD_KWARGS = tuple(f.name for f in dataclasses.fields(RewardParams))
"""The env kwargs that weigh the reward's terms and nothing else: the dynamics, the observation and
the outcome (success, safety) do not depend on them, so a policy trained under other weights plays
the same task."""

REWARD_TERMS = (
    "reward_success", "reward_collision", "reward_fall", "reward_zmp", "reward_ctrl", "reward_gap", "reward_stall", "reward_timeout",
)
"""The reward's terms, each in ``info``; the reward is their sum."""


# ---------------------------------------------------------------- observation


@dataclasses.dataclass(frozen=True)
class ObservationEntry:
    name: str
    low: float
    high: float
    doc: str


_MODES = (Mode.WALK, Mode.PUSH, Mode.PUSH_THROUGH, Mode.STAND)
_ONE_HOT = tuple(tuple(float(mode is m) for m in _MODES) for mode in _MODES)
"""The one-hot row of each mode, in :data:`_MODES`' order; ``_MODES.index(mode)`` finds it (by
identity, in C: an Enum's hash and its ``value`` are Python calls, and the env reads both at every step)."""
_MODE_VALUES = tuple(mode.value for mode in _MODES)

OBSERVATIONS = (
    ObservationEntry("cog_x_stance_m", -0.5, 0.5, "COG x relative to the stance ankle (the support frame) [m]"),
    ObservationEntry("cog_vx_m_s", -1.0, 1.0, "COG x velocity [m/s]"),
    ObservationEntry("cog_height_error_m", -0.5, 0.5, "COG height minus its planned height z_b above the ankles [m]"),
    ObservationEntry("phase", 0.0, 1.0, "fraction of the current single-support step elapsed (0 in double support)"),
    ObservationEntry("double_support", 0.0, 1.0, "1 while both feet carry the robot, else 0"),
    ObservationEntry("contact", 0.0, 1.0, "1 once the hand has felt the obstacle, else 0"),
    ObservationEntry("time_since_contact_s", 0.0, 10.0, "time since the first contact, 0 before it [s]"),
    ObservationEntry("steps_since_contact", 0.0, 10.0, "steps begun since the contact step, 0 before contact"),
    ObservationEntry("push_force_est_n", -50.0, 50.0, "push force of both hands estimated by the reaction-force observer, + forward [N]"),
    ObservationEntry("hand_x_base_m", -1.0, 1.0, "arm tip x in the pelvis frame [m]"),
    ObservationEntry("hand_z_base_m", -1.0, 1.0, "arm tip z in the pelvis frame [m]"),
    ObservationEntry("k_arm_n_m", 0.0, 2000.0, "the analytic arm spring k_arm of eq. 20 (eq. 30 where it stops on the stance foot), 0 before contact [N/m]"),
    ObservationEntry("l_stop_m", -1.0, 1.0, "the analytic l_stop of eq. 29, 0 before contact or without a step [m]"),
    ObservationEntry("k_arm_used_n_m", 0.0, 4000.0, "k_arm after the residual [N/m]"),
    ObservationEntry("l_stop_used_m", -1.0, 1.0, "l_stop after the residual [m]"),
    ObservationEntry("orbital_energy", -5.0, 5.0, "orbital energy per unit mass: eq. 13 before contact, eq. 24 after [J/kg]"),
    ObservationEntry("equilibrium_energy", -5.0, 5.0, "the energy to compare it with: 0 before contact (rest above the ankle), eq. 26 after, +5 where w_f^2 <= 0 (no saddle) [J/kg]"),
    ObservationEntry("zmp_margin_m", -0.3, 0.3, "smallest ZMP distance inside the support interval over the last step, -0.3 with no foot loaded [m]"),
    *(ObservationEntry(f"mode_{m.value}", 0.0, 1.0, f"1 in the controller's {m.name} mode, else 0 (one-hot)") for m in _MODES),
)
"""The entries of the observation vector (``observation_set="v0"``), in order; every value is clipped into its bounds."""

RESPONSE_OBSERVATIONS = (
    ObservationEntry("push_force_rate_n_s", -500.0, 500.0, "change of the estimated push over the last env step, per second [N/s]"),
    ObservationEntry("hand_travel_m", -0.5, 2.0, "world x travel of the front of the hand since contact, 0 before it [m]"),
    ObservationEntry("hand_speed_m_s", -1.0, 1.0, "world x speed of the front of the hand over the last env step [m/s]"),
    ObservationEntry("plan_l_stop_m", -1.0, 1.0, "the analytic l_stop of eq. 29 in the current plan (the contact's, a landing's or a re-plan's), 0 without one [m]"),
    ObservationEntry("plan_l_stop_used_m", -1.0, 1.0, "that l_stop after the residual [m]"),
)
"""The entries ``observation_set="v1"`` appends: how the obstacle responds to the push, and the
analytic controller's current decision."""

OBSERVATION_ENTRIES = {"v0": OBSERVATIONS, "v1": OBSERVATIONS + RESPONSE_OBSERVATIONS}
"""The entries of each observation set."""
OBS_LOW = np.array([e.low for e in OBSERVATIONS], dtype=np.float32)
OBS_HIGH = np.array([e.high for e in OBSERVATIONS], dtype=np.float32)
_OBS_LOW_64, _OBS_HIGH_64 = OBS_LOW.astype(np.float64).tolist(), OBS_HIGH.astype(np.float64).tolist()
_CLIP_BOUNDS = {
    "v0": (_OBS_LOW_64, _OBS_HIGH_64),
    "v1": (_OBS_LOW_64 + [e.low for e in RESPONSE_OBSERVATIONS], _OBS_HIGH_64 + [e.high for e in RESPONSE_OBSERVATIONS]),
}
"""The float64 bounds each entry is clipped into, per observation set: v0's as float32 rounds them
(its observation space), the response entries' as written."""


def _clipped(values: list, bounds: tuple[list, list]) -> np.ndarray:
    """``values`` clipped into ``bounds`` as float64, NaN to 0, then rounded to float32.

    ``low if v < low else high if v > high else v`` is ``min(max(v, low), high)`` (bounds with
    low < high), entry by entry in Python: for ~30 values faster than numpy, and than the builtins.
    """
    return np.array(
        [0.0 if v != v else (low if v < low else (high if v > high else v)) for v, low, high in zip(values, *bounds)],
        dtype=np.float32,
    )


def observation_values(measurement, status, energies: tuple[float, float], cog_z_m: float, zmp_margin_m: float) -> list:
    """The entries of :data:`OBSERVATIONS` (see :func:`observation`), not yet clipped."""
    contact = bool(status.contact)
    since = measurement.time_s - status.contact_time_s if contact else 0.0
    return [
        measurement.com_x_m - status.stance_x_m,
        measurement.com_vx_m_s,
        measurement.com_z_m - cog_z_m,
        status.phase,
        float(status.support == DOUBLE),
        float(contact),
        since,
        float(status.steps_since_contact),
        measurement.push_force_est_n,
        measurement.hand_x_base_m,
        measurement.hand_z_base_m,
        status.k_arm_n_m,
        status.l_stop_m,
        status.k_arm_used_n_m,
        status.l_stop_used_m,
        *energies,
        zmp_margin_m,
        *_ONE_HOT[_MODES.index(status.mode)],
    ]


def observation(measurement, status, energies: tuple[float, float], cog_z_m: float, zmp_margin_m: float) -> np.ndarray:
    """The observation vector of :data:`OBSERVATIONS` from a Measurement, a ControllerStatus and
    :func:`~lipm_push_env.control.controller.orbital_energies`.

    ``zmp_margin_m`` is the step's smallest margin (the measurement holds only its last period's).
    Non-finite entries (no ZMP with no foot loaded, eq. 26's +inf) clip to the nearer bound.
    """
    return _clipped(observation_values(measurement, status, energies, cog_z_m, zmp_margin_m), _CLIP_BOUNDS["v0"])


def response_values(force_rate_n_s: float, hand_travel_m: float, hand_speed_m_s: float, status) -> list:
    """The entries of :data:`RESPONSE_OBSERVATIONS`, not yet clipped."""
    return [force_rate_n_s, hand_travel_m, hand_speed_m_s, status.plan_l_stop_m, status.plan_l_stop_used_m]


# ---------------------------------------------------------------- action, outcome, reward


def action_to_residual(action: Any, params: ActionParams, mode: str = "residual") -> Residual:
    """The residual of an action: ``k_arm_scale = k_arm_scale_max ** a0``, ``l_stop_shift = a1 * l_stop_shift_max_m``.

    The scale is exponential so that it is never negative and symmetric in log space (a0 = -1 and +1
    divide and multiply by the same factor); a zero action gives ``Residual()`` exactly. With ``mode``
    "direct" the action sets k_arm and l_stop themselves: k_arm geometrically over
    ``direct_k_arm_range_n_m``, l_stop linearly over ``direct_l_stop_range_m`` (a = 0 at their
    geometric and arithmetic middle). Wrong shape, non-finite or out-of-range actions raise
    ValueError: they are bugs in the agent, not something to clip away silently.
    """
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (2,):
        raise ValueError(f"action must have shape (2,) (k_arm scale, l_stop shift), got shape {a.shape}")
    a0, a1 = a.tolist()
    if not (math.isfinite(a0) and math.isfinite(a1)):
        raise ValueError(f"action must be finite, got {[a0, a1]}")
    if abs(a0) > 1.0 or abs(a1) > 1.0:
        raise ValueError(f"action must lie in [-1, 1] in each entry, got {[a0, a1]}")
    if mode == "direct":
        (k_low, k_high), (l_low, l_high) = params.direct_k_arm_range_n_m, params.direct_l_stop_range_m
        return Residual(
            k_arm_n_m=math.sqrt(k_low * k_high) * (k_high / k_low) ** (0.5 * a0),
            l_stop_m=0.5 * (l_low + l_high) + 0.5 * a1 * (l_high - l_low),
        )
    return Residual(k_arm_scale=params.k_arm_scale_max**a0, l_stop_shift_m=a1 * params.l_stop_shift_max_m)


def reward_terms(
    outcome: str | None, success: bool, zmp_margin_m: float, action: np.ndarray, gap_m: float, weights: RewardParams
) -> dict[str, float]:
    """Each term of :data:`REWARD_TERMS` for one step (see ``Rewards`` in :class:`LipmPushEnv`)."""
    margin = zmp_margin_m if math.isfinite(zmp_margin_m) else -math.inf
    shaped = min(max(margin / weights.zmp_margin_scale_m, -1.0), 1.0)
    return {
        "reward_success": weights.success_reward if success else 0.0,
        "reward_collision": -weights.collision_penalty if outcome == COLLIDED else 0.0,
        "reward_fall": -weights.fall_penalty if outcome == FELL else 0.0,
        "reward_zmp": weights.zmp_margin_weight * shaped,
        "reward_ctrl": -weights.ctrl_cost_weight * float(np.dot(action, action)),
        "reward_gap": -weights.gap_weight * abs(gap_m - weights.gap_target_m) if outcome == STOPPED else 0.0,
        "reward_stall": -weights.stall_penalty if outcome == outcomes.STALLED else 0.0,
        "reward_timeout": -weights.timeout_penalty if outcome == TIMEOUT else 0.0,
    }


# ---------------------------------------------------------------- the environment


@dataclasses.dataclass(frozen=True)
class _Start:
    """The cached start of walking episodes: a snapshot and the hand's path after it."""

    snapshot: dict
    times_s: np.ndarray
    """Time of each recorded hand position (MuJoCo's last forward pass) [s]."""
    hand_front_x_m: np.ndarray
    """World x of the front of the hand at those times [m]."""


class LipmPushEnv(gym.Env, utils.EzPickle):
    """A humanoid biped walks into an unknown obstacle; a residual policy corrects its analytic push controller.

    ## Description

    The planar MuJoCo biped of *Collision Avoidance Method of Humanoid Robot with Arm Force*
    (35.6 kg, Table 1) walks forward on the linear inverted pendulum (LIPM) plan with its arms
    held forward. Its hand touches an obstacle it knows nothing about: a fixed wall, a box that
    slides with Coulomb friction, a box with viscous resistance or (v1) the paper's bending board,
    a plate on a spring. The analytic controller of the paper then pushes with an arm spring
    ``k_arm`` (eq. 20) and places its next foot ``l_stop`` ahead of the centre of gravity (eq. 29)
    so that it stops short of the obstacle; when the obstacle gives way it walks on while pushing
    (eqs. 31-32). The agent learns a *residual*: a correction to ``k_arm`` and ``l_stop``. A zero
    action is exactly the paper's controller, so a policy starts from the analytic baseline and
    only has to learn where it can do better.

    Two versions are registered (``lipm_push_env.envs.registration``), the same class with other
    defaults (the Arguments table has both columns):

    - ``LipmPush-v0`` (frozen): the residual is read where the controller decides at contact; a
      stop or a walk-on 3 steps after contact is a success; perfect sensing and model; walls,
      sliding and viscous boxes.
    - ``LipmPush-v1``: the residual acts at every decision, the observation shows how the obstacle
      responds, success is what the paper means (walk on where the obstacle gives way, stop where
      it cannot), the board joins the obstacles, and the robot's physics and sensing are
      randomised (:mod:`lipm_push_env.sim.randomize`).

    ## Action Space

    ``Box(-1, 1, (2,), float32)``:

    | index | action | maps to |
    |-------|--------|---------|
    | 0 | k_arm scale | ``k_arm_scale = k_arm_scale_max ** a0`` (default in [1/2, 2], never negative) |
    | 1 | l_stop shift | ``l_stop_shift_m = a1 * l_stop_shift_max_m`` (default +-0.05 m) |

    Where the controller reads them (``residual_scope``; before contact the action has no effect):

    - ``"contact"`` (v0): the k_arm scale once, in the stop plan made at the contact update (from
      the action chosen before the contact was observed); the arm spring and each landing's
      eq. 29 keep that k_arm. The l_stop shift in every foothold planned after contact (the
      contact plan's, each landing's eq. 29 step, each push-through step).
    - ``"every_decision"`` (v1): the arm spring's gain is the analytic k_arm times the current
      scale at every control update; each landing's eq. 29 uses it; the shift moves every
      foothold planned after contact; and a new action while pushing re-plans the step in
      progress (the COG with the new spring and, while the swing foot has 0.4 s or more to go,
      its foothold) or the push-through step (a stop on the stance foot, once decided, keeps its plan).

    ``action_mode="direct"`` is the ablation of the residual structure (no version registers it):
    the same controller, but a0 sets k_arm itself, geometrically over ``direct_k_arm_range_n_m``,
    and a1 the distance of every foothold after contact ahead of the COG's state at touch-down,
    linearly over ``direct_l_stop_range_m``, in place of eq. 20's k_arm, eq. 29's l_stop and the
    push-through step's foothold; the analytic values are not used (a zero action is the middle
    of both ranges, not the paper's controller).

    An action of the wrong shape, with NaN or infinity, or outside [-1, 1] raises ValueError
    (stable-baselines3 clips its actions to the space before stepping).

    ## Observation Space

    ``Box(low, high, (n,), float32)`` with finite bounds, n = 22 (v0) or 27 (v1); each value is
    clipped into its bounds. Only what the robot itself could know enters: no obstacle kind, mass,
    friction, damping, stiffness or position, no perturbation. In v1 (``observation_set="v1"``)
    the COG, its velocity and the force are the estimates the controller last acted on (delayed
    and noisy under randomisation), and five entries follow the 22 of v0:

    __OBSERVATIONS__

    ## Rewards

    The reward of a step is the sum of these terms, each reported in ``info`` under its name:

    - ``reward_success``: ``success_reward`` on the step that decides a success
      (``info["is_success"]``, see Episode End), else 0;
    - ``reward_collision``: ``-collision_penalty`` when a robot geom other than the hands touches
      the obstacle (terminal);
    - ``reward_fall``: ``-fall_penalty`` on a fall (terminal);
    - ``reward_zmp``: ``zmp_margin_weight * clip(m / zmp_margin_scale_m, -1, 1)`` every step, with
      ``m`` the smallest ZMP margin inside the support interval over the step's control periods
      (negative outside; -1 when no foot is loaded);
    - ``reward_ctrl``: ``-ctrl_cost_weight * |a|^2`` every step, so the residual stays near zero
      where it does not help;
    - ``reward_stall``: ``-stall_penalty`` on a "stalled" step (v1's rules; 0 by default, 5 in v1:
      stopping where the task asked to walk on, or out of reach, fails the task, if safely);
    - ``reward_timeout``: ``-timeout_penalty`` on the step that reaches the time limit with no
      other outcome ("timeout"; 0 by default and in v1);
    - ``reward_gap``: ``-gap_weight * |gap - gap_target_m|`` on a "stopped" step, ``gap`` the
      distance from the robot's front surface to the obstacle: stop short of it, not far away.

    ## Starting State

    Episodes start from steady walking: once per environment instance (lazily, at the first
    reset) the robot walks from standing to ``lead_in_s`` before the start of walking step
    ``contact_step``; that snapshot is cached together with the path of its hand over the
    contact step. Each reset restores the snapshot and places the obstacle's face where the front
    of the hand will be at ``t_step_start + contact_phase * T``, so the hand touches at the
    scenario's contact phase. Uniform noise of half-width ``reset_noise_scale`` is added to the
    robot's joint positions and velocities (not the obstacle's), seeded by ``reset(seed=...)``.

    The scenario is drawn at every reset from ``scenario_ranges``: the obstacle kind by its
    weights, then mass, friction, damping, contact phase (and, where boards can be drawn, a
    board's stiffness) uniformly. With ``randomization`` (v1) a
    :class:`~lipm_push_env.sim.randomize.Perturbation` is drawn next, from the same ``np_random``:
    robot mass scale, floor friction, servo strength, estimate delay, force noise and bias, COM
    noise; it acts from the episode's start on (the cached walk is the nominal robot's).
    ``reset(options=...)`` pins any of them: ``obstacle_kind`` ("wall", "sliding", "viscous",
    "board"), ``obstacle_mass_kg``, ``friction``, ``damping_n_s_m``, ``contact_phase`` (0-1),
    ``stiffness_n_m``, and every field of ``Perturbation`` (also without ``randomization``, for
    robustness sweeps); ``start_from_standing=True`` starts the episode standing instead, one
    control period after t = 0 (with no noise). Unknown keys or out-of-range values raise
    ValueError. A wall ignores mass, friction, damping and stiffness; a sliding box has Coulomb
    friction and no damping; a viscous box damping and no Coulomb friction; a board is a 2 kg
    plate on the scenario's spring, damped at 20% of critical.

    ## Episode End

    ``info["outcome"]`` is one of :data:`lipm_push_env.envs.outcomes.OUTCOMES`, decided by
    ``success_rule`` (:mod:`lipm_push_env.envs.outcomes` holds the rules):

    - ``"contact"`` (v0): "stopped" (success): after the contact, on both feet, COG speed below
      ``rest_speed_m_s`` for ``rest_hold_s``; "pushed_through" (success): ``push_through_steps``
      steps after the contact while pushing a box that gives way; both terminate the episode.
    - ``"task"`` (v1): what the obstacle demands (``info["demand"]``) comes from its physics: a
      viscous box, or a sliding box with ``mu m g <= give_way_fraction * f_max``, must be walked
      on; a wall, a board, or a box with ``mu m g >= f_max`` must be stopped at; in between,
      either counts. A rest as above ends the episode as "stopped" where a stop is allowed and the
      front surface is at most ``stop_gap_max_m`` from the obstacle (the hand still touches it),
      else as "stalled" (safe, no success). A walk-on is judged at the time limit:
      "pushed_through" (``truncated``) when, since contact, the robot began ``walk_on_steps``
      steps and its COG travelled ``walk_on_travel_m``, else "timeout".
    - both: "collided" when a robot geom other than the hands touches the obstacle; "fell" when
      the upper body pitches or the COG drops beyond ``TrackingParams``' limits (terminal).

    ``truncated`` after ``time_limit_steps`` (the registrations' ``max_episode_steps``: 80 steps,
    8 s at the default 10 Hz), with the outcome "timeout" where none is decided (v1: or the
    walk-on's verdict). ``info["is_success"]`` is True exactly on a success and
    ``info["is_safe"]`` while there is no collision and no fall. ``info`` also holds the scenario
    (``info["scenario"]``, a dict of the reset options), the perturbation, the demand, every reward
    term, ``zmp_margin_m``, the residual used, the contact state, the gap, the COG's travel since
    contact, the obstacle's position and the true push force from the simulator's contacts (for
    evaluation only: none of it is in the observation).

    ## Arguments

    ``gymnasium.make("lipm_push_env:LipmPush-v1", **kwargs)`` (or ``"LipmPush-v1"`` once
    ``lipm_push_env`` is imported; ``-v0`` likewise) or ``LipmPushEnv(**kwargs)``, whose defaults
    are v0's. The parameter sets (``gait``, ``servo``, ``arm``, ``sim``, ``tracking``, ``push``,
    ``scenario_ranges``, ``randomization``) take the dataclass of :mod:`lipm_push_env.core.params` (or
    :mod:`lipm_push_env.sim.randomize`), a mapping of its fields (YAML ``env_kwargs``) or None for
    the defaults (``randomization=None``: no randomisation). ``xml_file`` can only name the
    shipped biped (``assets/biped.xml``): the simulation builds that model with the parameter
    sets applied and reads the robot by its names.

    Like Gymnasium's MuJoCo environments, ``env.unwrapped.model`` and ``env.unwrapped.data`` are
    the live ``MjModel`` and ``MjData`` (a reset copies into the same ``MjData``), and
    ``env.unwrapped.frame_skip`` is the physics steps per env step: ``dt == model.opt.timestep *
    frame_skip``.

    Rendering: ``"rgb_array"`` (uint8, height x width x 3) and ``"depth_array"`` (float32 OpenGL
    depth buffer) come from the model's ``side`` camera, which tracks the robot's centre of mass.
    They work headless: with ``MUJOCO_GL`` unset and no display the environment sets it to egl
    (else osmesa) before its first frame, or raises RuntimeError saying what is missing.
    ``"human"`` opens a window (``width`` x ``height``) on the same camera, drawn in the calling
    thread at each reset and step, and raises RuntimeError when there is no display.
    ``metadata["render_fps"]`` is ``1 / dt``.

    __ARGUMENTS__

    ## Version History

    - v1: the residual at every decision, the response observation (27 entries), the task's
      success rules with the "stalled" outcome and ``is_safe``, the board, domain randomisation
      of the robot's physics and sensing.
    - v0: first release: residual on k_arm and l_stop over the paper's controller; wall, sliding
      and viscous obstacles; 10 Hz env steps over 50 Hz control and 2 ms physics. Frozen (its
      trajectories are fingerprinted by ``scripts/env_fingerprint.py``); Gymnasium reports it as
      superseded by v1 when made.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 10}

    def __init__(
        self,
        xml_file: str | None = None,
        control_periods_per_step: int = EpisodeParams.control_periods_per_step,
        contact_step: int = EpisodeParams.contact_step,
        lead_in_s: float = EpisodeParams.lead_in_s,
        walk_steps: int = EpisodeParams.walk_steps,
        reset_noise_scale: float = EpisodeParams.reset_noise_scale,
        time_limit_steps: int = EpisodeParams.time_limit_steps,
        rest_speed_m_s: float = OutcomeParams.rest_speed_m_s,
        rest_hold_s: float = OutcomeParams.rest_hold_s,
        push_through_steps: int = OutcomeParams.push_through_steps,
        walk_on_steps: int = OutcomeParams.walk_on_steps,
        walk_on_travel_m: float = OutcomeParams.walk_on_travel_m,
        stop_gap_max_m: float = OutcomeParams.stop_gap_max_m,
        give_way_fraction: float = OutcomeParams.give_way_fraction,
        k_arm_scale_max: float = ActionParams.k_arm_scale_max,
        l_stop_shift_max_m: float = ActionParams.l_stop_shift_max_m,
        direct_k_arm_range_n_m: tuple[float, float] = ActionParams.direct_k_arm_range_n_m,
        direct_l_stop_range_m: tuple[float, float] = ActionParams.direct_l_stop_range_m,
        success_reward: float = RewardParams.success_reward,
        collision_penalty: float = RewardParams.collision_penalty,
        fall_penalty: float = RewardParams.fall_penalty,
        zmp_margin_weight: float = RewardParams.zmp_margin_weight,
        zmp_margin_scale_m: float = RewardParams.zmp_margin_scale_m,
        ctrl_cost_weight: float = RewardParams.ctrl_cost_weight,
        gap_weight: float = RewardParams.gap_weight,
        gap_target_m: float = RewardParams.gap_target_m,
        stall_penalty: float = RewardParams.stall_penalty,
        timeout_penalty: float = RewardParams.timeout_penalty,
        scenario_ranges: ScenarioRanges | Mapping[str, Any] | None = None,
        gait: GaitParams | Mapping[str, Any] | None = None,
        servo: ServoParams | Mapping[str, Any] | None = None,
        arm: ArmParams | Mapping[str, Any] | None = None,
        sim: SimParams | Mapping[str, Any] | None = None,
        tracking: TrackingParams | Mapping[str, Any] | None = None,
        push: PushParams | Mapping[str, Any] | None = None,
        action_mode: str = "residual",
        residual_scope: str = "contact",
        success_rule: str = "contact",
        observation_set: str = "v0",
        randomization: RandomizationRanges | Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
    ):
        arguments = {name: value for name, value in locals().items() if name not in ("self", "__class__")}
        utils.EzPickle.__init__(self, **arguments)
        if xml_file is not None and os.path.realpath(xml_file) != os.path.realpath(asset_path()):
            raise ValueError(
                f"xml_file must be None or {asset_path()} (the shipped biped), got {xml_file!r}: "
                "the simulation builds that model with the parameter sets applied"
            )
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {render_mode!r}")
        for name, value in (("width", width), ("height", height)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name, value, allowed in (
            ("action_mode", action_mode, ACTION_MODES),
            ("residual_scope", residual_scope, RESIDUAL_SCOPES), ("success_rule", success_rule, outcomes.RULES),
            ("observation_set", observation_set, OBSERVATION_SETS),
        ):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
        self.action_mode, self.residual_scope = action_mode, residual_scope
        self.success_rule, self.observation_set = success_rule, observation_set
        self.randomization = None if randomization is None else params_from(RandomizationRanges, randomization, "randomization")
        """Where each episode's perturbation is drawn from (:mod:`lipm_push_env.sim.randomize`); None: nominal."""
        self.episode = EpisodeParams(
            control_periods_per_step=control_periods_per_step, contact_step=contact_step, lead_in_s=lead_in_s,
            walk_steps=walk_steps, reset_noise_scale=reset_noise_scale, time_limit_steps=time_limit_steps,
        )
        self.outcome_params = OutcomeParams(
            rest_speed_m_s=rest_speed_m_s, rest_hold_s=rest_hold_s, push_through_steps=push_through_steps,
            walk_on_steps=walk_on_steps, walk_on_travel_m=walk_on_travel_m, stop_gap_max_m=stop_gap_max_m,
            give_way_fraction=give_way_fraction,
        )
        self.action_params = ActionParams(
            k_arm_scale_max=k_arm_scale_max, l_stop_shift_max_m=l_stop_shift_max_m,
            direct_k_arm_range_n_m=_pair(direct_k_arm_range_n_m), direct_l_stop_range_m=_pair(direct_l_stop_range_m),
        )
        self.rewards = RewardParams(
            success_reward=success_reward, collision_penalty=collision_penalty, fall_penalty=fall_penalty,
            zmp_margin_weight=zmp_margin_weight, zmp_margin_scale_m=zmp_margin_scale_m, ctrl_cost_weight=ctrl_cost_weight,
            gap_weight=gap_weight, gap_target_m=gap_target_m, stall_penalty=stall_penalty,
            timeout_penalty=timeout_penalty,
        )
        self.scenario_ranges = params_from(ScenarioRanges, scenario_ranges, "scenario_ranges")
        self.gait = params_from(GaitParams, gait, "gait")
        self.sim_params = params_from(SimParams, sim, "sim")
        self.push = params_from(PushParams, push, "push")
        self.simulation = Simulation(
            n_steps=self.episode.walk_steps,
            gait=self.gait,
            servo=params_from(ServoParams, servo, "servo"),
            arm=params_from(ArmParams, arm, "arm"),
            sim=self.sim_params,
            tracking=params_from(TrackingParams, tracking, "tracking"),
            push=self.push,
            residual_scope=residual_scope,
        )
        self._step_s = self.dt
        """:attr:`dt` as built (the step's own uses read it: a property chain into MuJoCo costs ~1 us)."""
        self.metadata = {**self.metadata, "render_fps": 1.0 / self.dt}
        self.render_mode = render_mode
        self.width, self.height = width, height
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        entries = OBSERVATION_ENTRIES[observation_set]
        self.observation_space = spaces.Box(
            np.array([e.low for e in entries], np.float32), np.array([e.high for e in entries], np.float32), dtype=np.float32
        )
        self.scenario: Scenario | None = None
        self.obstacle: ObstacleParams | None = None
        self.record_periods = False
        """When True, :attr:`periods` keeps each control period's (measurement, status, base x) of the last step."""
        self.periods: list[tuple[Any, Any, float]] = []
        self._start: _Start | None = None
        self._measurement = None
        self.start_time_s = 0.0
        """Simulated time at the last reset [s]; ``info["time_s"]`` counts from it."""
        self.rest_time_s = 0.0
        """How long the robot has been :func:`~lipm_push_env.envs.outcomes.at_rest`, counted in env steps [s]."""
        self.perturbation = NOMINAL
        """The robot's physics and sensing perturbation of the current episode."""
        self.demand: str | None = None
        """What the current obstacle demands (:func:`~lipm_push_env.envs.outcomes.requirement`)."""
        self.steps = 0
        """Env steps taken since the last reset."""
        self._contact_com_x = math.nan
        self._previous_force = self._previous_hand = math.nan
        self._renderer = None

    # -- MuJoCo's conventions -----------------------------------------------------------------

    @property
    def model(self) -> mujoco.MjModel:
        """The live ``MjModel`` of the simulation (as in Gymnasium's MuJoCo envs)."""
        return self.simulation.model

    @property
    def data(self) -> mujoco.MjData:
        """The live ``MjData``: the same object for the env's lifetime (resets copy into it)."""
        return self.simulation.data

    @property
    def frame_skip(self) -> int:
        """Physics timesteps per env step: control periods per step times timesteps per period."""
        return self.episode.control_periods_per_step * self.sim_params.steps_per_control

    @property
    def dt(self) -> float:
        """Simulated time of one env step, ``model.opt.timestep * frame_skip`` [s]."""
        return self.model.opt.timestep * self.frame_skip

    @property
    def controller(self):
        return self.simulation.controller

    @property
    def np_random(self) -> np.random.Generator:
        """Gymnasium's ``np_random``, the sensing's noise settled first: the sensing draws its noise
        in blocks (:class:`~lipm_push_env.sim.randomize.Sensing`), and whoever reads the generator
        gets it where one draw per control update would have left it."""
        self._settle_noise()
        return gym.Env.np_random.fget(self)

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._settle_noise()
        gym.Env.np_random.fset(self, value)

    def _settle_noise(self) -> None:
        simulation = self.__dict__.get("simulation")  # absent while __init__ builds it
        if simulation is not None:
            simulation.settle_noise()

    # -- reset --------------------------------------------------------------------------------

    def _contact_step_start_s(self) -> float:
        return self.simulation.plan.steps[self.episode.contact_step].t_start_s

    def _cached_start(self) -> _Start:
        """Walk once from standing (no obstacle): the snapshot ``lead_in_s`` before the contact
        step and the front x of the hand over the whole contact step."""
        if self._start is not None:
            return self._start
        sim = self.simulation
        sim.reset_standing()
        sim.configure_obstacle(ObstacleParams(kind="none"))
        period = 1.0 / self.sim_params.control_rate_hz
        t_step = self._contact_step_start_s()
        start_periods = round((t_step - self.episode.lead_in_s) / period)
        if start_periods < 1:
            raise ValueError(
                f"lead_in_s ({self.episode.lead_in_s}) must leave at least one control period of walking before it: "
                f"the contact step starts at {t_step:.3f} s"
            )
        end_periods = math.ceil((t_step + self.gait.step_period_s) / period) + 1
        sim.run_until(start_periods * period)
        snapshot = sim.snapshot()
        times, front = [], []
        while sim.data.time < end_periods * period - 1e-9:
            sim.advance()
            times.append(sim.data.time - sim.model.opt.timestep)
            front.append(sim.hand_front_x())
        self._start = _Start(snapshot, np.array(times), np.array(front))
        return self._start

    def _episode_from(self, options: Mapping[str, Any] | None):
        """(scenario, perturbation, start standing) of the next episode: drawn, then pinned by ``options``."""
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options must be a mapping with keys from {RESET_OPTIONS}, got {type(options).__name__}")
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS), key=str)
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; the options are {RESET_OPTIONS}")
        standing = options.pop(START_OPTION, False)
        if not isinstance(standing, (bool, np.bool_)):
            raise ValueError(f"reset option {START_OPTION} must be True or False, got {standing!r}")
        # Draw even when every key is pinned, so a seed gives the same noise whatever is pinned.
        scenario = pin_scenario(
            sample_scenario(self.np_random, self.scenario_ranges), {k: v for k, v in options.items() if k in SCENARIO_KEYS}
        )
        period = 1.0 / self.sim_params.control_rate_hz
        drawn = NOMINAL if self.randomization is None else draw(self.np_random, self.randomization, period)
        perturbation = pin(drawn, options)
        perturbation.delay_periods(period)  # a pinned delay must be a whole number of control periods
        return scenario, perturbation, bool(standing)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        scenario, perturbation, standing = self._episode_from(options)
        start = self._cached_start()
        t_contact = self._contact_step_start_s() + scenario.contact_phase * self.gait.step_period_s
        obstacle = obstacle_params(scenario, float(np.interp(t_contact, start.times_s, start.hand_front_x_m)))
        sim = self.simulation
        self.controller.residual = Residual()
        if standing:
            sim.reset_standing()
            sim.configure_obstacle(obstacle)
            self._perturb(perturbation)
            # The controller reports its status from its first update on: run that one period.
            self._measurement = sim.advance()
        else:
            sim.restore(start.snapshot)
            sim.configure_obstacle(obstacle)
            self._perturb(perturbation)
            self._add_reset_noise()
            self._measurement = sim.measure()
        self.scenario, self.obstacle, self.perturbation = scenario, obstacle, perturbation
        self.demand = outcomes.requirement(
            scenario.obstacle_kind, scenario.obstacle_mass_kg, scenario.friction, self.push.f_max_n,
            self.outcome_params.give_way_fraction,
        )
        self._scenario_options, self._perturbation_options = scenario.as_options(), perturbation.as_options()
        self.start_time_s = self._measurement.time_s
        self.rest_time_s = 0.0
        self.steps = 0
        self._contact_com_x = math.nan
        self.periods = []
        status = self.controller.status
        self._previous_force, self._previous_hand = self._sensed_force(), status.hand_front_x_m
        obs = self._observation(self._measurement, status, self._measurement.zmp_margin_m)
        if self.render_mode == "human":
            self.render()
        return obs, self._info(status, None, False, dict.fromkeys(REWARD_TERMS, 0.0), self._measurement.zmp_margin_m, Residual(), self.gap_m)

    def _perturb(self, perturbation) -> None:
        """Apply the episode's perturbation (nothing to do where this and the last are nominal)."""
        if perturbation != NOMINAL or self.simulation.perturbation != NOMINAL:
            self.simulation.perturb(perturbation, self.np_random)

    def _sensed_force(self) -> float:
        """The push estimate the controller received last (0 before its first update)."""
        sensed = self.simulation.sensed
        return 0.0 if sensed is None else sensed.push_force_est_n

    def _add_reset_noise(self) -> None:
        scale = self.episode.reset_noise_scale
        if scale == 0:
            return
        b, data = self.simulation.biped, self.simulation.data
        qpos = np.concatenate([b.root_qpos, b.leg_qpos, b.arm_qpos])
        dof = np.concatenate([b.root_dof, b.leg_dof, b.arm_dof])
        data.qpos[qpos] += self.np_random.uniform(-scale, scale, qpos.size)
        data.qvel[dof] += self.np_random.uniform(-scale, scale, dof.size)
        mujoco.mj_forward(self.simulation.model, data)

    # -- step ---------------------------------------------------------------------------------

    def step(self, action):
        if self.scenario is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64)
        residual = action_to_residual(a, self.action_params, self.action_mode)  # checks its shape and range
        sim = self.simulation
        self.controller.residual = residual
        margin = math.inf
        collided = fell = False
        self.periods = []
        periods = self.episode.control_periods_per_step
        for period in range(periods):
            # The step's last period is measured in full; the others only checked (margin, collision, fall).
            full = self.record_periods or period == periods - 1
            if full:
                m = sim.advance()
                period_margin, collided, fell = m.zmp_margin_m, m.collided, m.fell
                if self.record_periods:
                    self.periods.append((m, self.controller.status, sim.biped.pelvis_pose(sim.data)[0]))
            else:
                period_margin, collided, fell = sim.advance_checked()
            margin = period_margin if period_margin < margin else margin  # min(margin, period_margin)
            if collided or fell:
                m = m if full else sim.measure()
                break
        self._measurement = m
        self.steps += 1
        status = self.controller.status
        if status.contact and self._contact_com_x != self._contact_com_x:
            self._contact_com_x = m.com_x_m
        gap = self.gap_m  # read once: the outcome, the reward and the info use it
        outcome = self._outcome(status, m, collided, fell, gap)
        success = self._success(outcome)
        # Both come only at the time limit, which cuts the episode (the task rules judge a walk-on there).
        truncated = outcome == TIMEOUT or (self.success_rule == "task" and outcome == outcomes.PUSHED_THROUGH)
        terms = reward_terms(outcome, success, margin, a, gap, self.rewards)
        obs = self._observation(m, status, margin)
        if self.render_mode == "human":
            self.render()
        terminated = outcome is not None and not truncated
        return obs, sum(terms.values()), terminated, truncated, self._info(status, outcome, success, terms, margin, residual, gap)

    @property
    def travel_since_contact_m(self) -> float:
        """Forward travel of the COG since the end of the env step in which the hand first felt the
        obstacle (0 before contact) [m]."""
        if self._contact_com_x != self._contact_com_x:
            return 0.0
        return self._measurement.com_x_m - self._contact_com_x

    def _outcome(self, status, m, collided: bool, fell: bool, gap_m: float) -> str | None:
        """The outcome of the episode at this step under :attr:`success_rule`, or None while it goes on."""
        pushing_through = status.mode is Mode.PUSH_THROUGH
        resting = outcomes.at_rest(status.contact, status.support == DOUBLE, pushing_through, m.com_vx_m_s, self.outcome_params)
        self.rest_time_s = self.rest_time_s + self._step_s if resting else 0.0
        last = self.steps >= self.episode.time_limit_steps
        if self.success_rule == "contact":
            decided = outcomes.contact_outcome(
                collided, fell, self.rest_time_s, pushing_through, status.steps_since_contact, self.outcome_params
            )
            return TIMEOUT if decided is None and last else decided
        return outcomes.task_outcome(
            collided, fell, self.rest_time_s, gap_m, self.demand, last, bool(status.contact),
            status.steps_since_contact, self.travel_since_contact_m, self.outcome_params,
        )

    def _success(self, outcome: str | None) -> bool:
        if self.success_rule == "contact":
            return outcomes.contact_success(outcome)
        return outcomes.task_success(outcome, self.demand)

    def energies(self, measurement, status) -> tuple[float, float]:
        """:func:`~lipm_push_env.control.controller.orbital_energies` of a measurement under a status, for this robot."""
        return orbital_energies(
            status, measurement.com_x_m, measurement.com_vx_m_s, self.gait.cog_height_m, self.simulation.biped.robot_mass_kg
        )

    def _observation(self, measurement, status, margin: float) -> np.ndarray:
        if self.observation_set == "v0":
            return observation(measurement, status, self.energies(measurement, status), self.controller.cog_z_m, margin)
        # v1: the estimates as the robot has them (delayed, noisy: what its controller acted on last).
        sensed = self.simulation.sensed
        if sensed is not None:
            measurement = with_sensed_estimates(measurement, sensed)
        base = observation_values(measurement, status, self.energies(measurement, status), self.controller.cog_z_m, margin)
        force, hand = measurement.push_force_est_n, status.hand_front_x_m
        travel = hand - status.contact_hand_x_m if status.contact else 0.0
        step_s = self._step_s
        rate = (force - self._previous_force) / step_s if self.steps else 0.0
        speed = (hand - self._previous_hand) / step_s if self.steps else 0.0
        self._previous_force, self._previous_hand = force, hand
        return _clipped(base + response_values(rate, travel, speed, status), _CLIP_BOUNDS["v1"])

    @property
    def gap_m(self) -> float:
        """Distance from the robot's front surface to the obstacle's face now (negative: inside it)."""
        return self._measurement.obstacle_x_m - self.simulation.front_surface_x()

    def _info(
        self, status, outcome: str | None, success: bool, terms: dict[str, float], margin: float, residual: Residual,
        gap_m: float,
    ) -> dict[str, Any]:
        m = self._measurement
        return {
            "is_success": success,
            "is_safe": outcomes.is_safe(outcome),
            "outcome": outcome or TIMEOUT,
            "demand": self.demand,
            "scenario": dict(self._scenario_options),
            "perturbation": dict(self._perturbation_options),
            "travel_since_contact_m": self.travel_since_contact_m,
            **terms,
            "zmp_margin_m": margin,
            "time_s": m.time_s - self.start_time_s,
            "mode": _MODE_VALUES[_MODES.index(status.mode)],
            "contact": bool(status.contact),
            "k_arm_scale": residual.k_arm_scale,
            "l_stop_shift_m": residual.l_stop_shift_m,
            "gap_m": gap_m,
            "obstacle_x_m": m.obstacle_x_m,
            "push_force_est_n": m.push_force_est_n,
            "push_force_true_n": m.push_force_true_n,
        }

    # -- rendering ----------------------------------------------------------------------------

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() was called without a render_mode: pass render_mode='rgb_array', 'depth_array' or 'human' "
                f'to gymnasium.make("{ENV_ID}", render_mode=...)'
            )
            return None
        if self._renderer is None:
            model = self.simulation.model
            if self.render_mode == "human":
                self._renderer = WindowRenderer(model, CAMERA, self.width, self.height)
            else:
                self._renderer = OffscreenRenderer(model, self.width, self.height, CAMERA, depth=self.render_mode == "depth_array")
        return self._renderer.render(self.simulation.data)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n    ".join(lines)


def _pair(value: Any) -> Any:
    """A list from YAML or JSON as the tuple the parameter sets hold (anything else as given, for them to reject)."""
    return tuple(value) if isinstance(value, list) else value


_GROUPS = (
    ("scenario_ranges", "ScenarioRanges: kind weights and (low, high) ranges drawn at reset"),
    ("gait", "GaitParams: stride, step period T, COG height z_b, ..."),
    ("servo", "ServoParams: leg servo gains and torque limits"),
    ("arm", "ArmParams: arm torque limits, contact posture, hold gains"),
    ("sim", "SimParams: physics timestep, control rate, integrator"),
    ("tracking", "TrackingParams: the walking tracker and the fall limits"),
    ("push", "PushParams: f_max, l_r, contact and give-way thresholds, use_arm_force"),
)
_CHOICES = (
    ("action_mode", "'residual' (corrections to the analytic k_arm and l_stop) or 'direct' (the action sets them; see Action Space)"),
    ("residual_scope", "where the controller reads the residual: 'contact' or 'every_decision' (see Action Space)"),
    ("success_rule", "the outcome rules: 'contact' or 'task' (see Episode End)"),
    ("observation_set", "'v0' (22 entries) or 'v1' (27: the estimates as sensed, and the response)"),
    ("randomization", "RandomizationRanges of lipm_push_env.sim.randomize, or None for the nominal robot"),
)


def _arguments_table() -> str:
    """Every kwarg with its default in v0 (the class's) and v1 (the class's updated by V1_KWARGS)."""

    def v1(name: str, v0_default: str) -> str:
        return repr(V1_KWARGS[name]) if name in V1_KWARGS else v0_default

    rows = [("xml_file", "None", "None", "None or the path of the shipped assets/biped.xml")]
    for cls in (EpisodeParams, OutcomeParams, ActionParams, RewardParams):
        rows += [(f.name, repr(f.default), v1(f.name, repr(f.default)), f.metadata["doc"]) for f in dataclasses.fields(cls)]
    rows += [(name, "None", v1(name, "None"), doc) for name, doc in _GROUPS]
    defaults = {"action_mode": "'residual'", "residual_scope": "'contact'", "success_rule": "'contact'", "observation_set": "'v0'", "randomization": "None"}
    rows += [(name, defaults[name], v1(name, defaults[name]), doc) for name, doc in _CHOICES]
    rows += [
        ("render_mode", "None", "None", "'human', 'rgb_array', 'depth_array' or None"),
        ("width, height", "480, 480", "480, 480", "image size of the rendered frames [pixels]"),
    ]
    return _table(("argument", "v0 default", "v1 default", "meaning"), rows)


def _observations_table() -> str:
    rows = [(str(i), e.name, f"[{e.low:g}, {e.high:g}]", "v0, v1" if i < len(OBSERVATIONS) else "v1", e.doc)
            for i, e in enumerate(OBSERVATION_ENTRIES["v1"])]
    return _table(("index", "name", "bounds", "in", "meaning"), rows)


LipmPushEnv.__doc__ = LipmPushEnv.__doc__.replace("__OBSERVATIONS__", _observations_table()).replace("__ARGUMENTS__", _arguments_table())
