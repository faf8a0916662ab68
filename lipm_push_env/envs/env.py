"""The Gymnasium environment of residual learning on top of the analytic controller: one class,
:class:`LipmPushEnv`, for every task version.

One episode, in one direction: :meth:`LipmPushEnv.reset` draws a
:class:`~lipm_push_env.envs.scenarios.Scenario` and (v1) a :class:`~lipm_push_env.sim.randomize.Perturbation`
(or pins them from ``options``), restores a cached snapshot of steady walking, places the obstacle
where the hand will touch it at the scenario's contact phase and applies the perturbation; each
:meth:`LipmPushEnv.step` turns the action into a :class:`~lipm_push_env.core.params.Residual` for
the controller (the task's action mapping, :mod:`lipm_push_env.envs.actions`), runs a few control
periods of the shared :class:`~lipm_push_env.sim.simulation.Simulation` and turns what the robot
measured (and, in v1, what it sensed) into the observation (:mod:`lipm_push_env.envs.observations`),
the reward terms (:mod:`lipm_push_env.envs.rewards`) and the outcome
(:mod:`lipm_push_env.envs.outcomes`). Which of each a version uses is its task spec
(:mod:`lipm_push_env.envs.tasks`), chosen at construction. The controller decides; the environment
only observes and scores (the observation's orbital energies, eqs. 13, 24 and 26, come from
:func:`lipm_push_env.control.controller.orbital_energies`, which knows the controller's decision).

The class docstring is the user's reference (``help(LipmPushEnv)``); its tables of arguments and
observations are built from the task specs, the registered versions and the parameter dataclasses,
so they cannot drift from the code.
"""
from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
import os
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces, utils

from lipm_push_env.control.controller import Mode, orbital_energies
from lipm_push_env.control.gait import DOUBLE
from lipm_push_env.core.params import (
    ArmParams,
    GaitParams,
    ObstacleParams,
    Params,
    PushParams,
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
from lipm_push_env.sim.obstacles import KINDS as OBSTACLE_UNITS
from lipm_push_env.sim.rendering import OffscreenRenderer, WindowRenderer
from lipm_push_env.sim.simulation import Simulation

from . import outcomes
from .actions import ACTION_MODES, ActionParams
from .outcomes import TIMEOUT, OutcomeParams, StepFacts
from .registration import ENV_ID, ENV_ID_V1, ENV_ID_V2, ENV_ID_V3, HISTORY, MAX_EPISODE_STEPS, VERSIONS  # noqa: F401  (re-exported: the ids and the time limit)
from .rewards import REWARD_TERMS, RewardParams
from .obstacle_demands import demand as unit_demand
from .scenarios import (
    GAIT_COMMAND_KEYS,
    SCENARIO_KEYS,
    UNIT_KINDS,
    GaitCommand,
    GaitCommandRanges,
    Scenario,
    ScenarioRanges,
    obstacle_params,
    pin_gait_command,
    pin_scenario,
    sample_gait_command,
    sample_scenario,
)
from .tasks import TASKS, TaskSpec, task_spec

START_OPTION = "start_from_standing"
"""``reset(options=...)`` key: True starts the episode standing at t = 0 instead of from the snapshot."""
UNIT_PARAMS_OPTION = "obstacle_params"
"""``reset(options=...)`` key: a mapping that pins fields of the parameters of a kind of
:data:`~lipm_push_env.envs.scenarios.UNIT_KINDS` (its unit's parameter dataclass, e.g.
:class:`~lipm_push_env.sim.obstacles.door.DoorParams`), over the drawn ones."""
RESET_OPTIONS = (*SCENARIO_KEYS, *PERTURBATION_KEYS, *GAIT_COMMAND_KEYS, START_OPTION, UNIT_PARAMS_OPTION)
START_CACHE_SIZE = 16
"""Starts of steady walking (one per gait) an env keeps, the least recently used dropped first.
Making one walks ~4 s from standing: 33-45 ms of wall time (T = 0.7-1.3 s), about what a whole
v0 episode of zero actions costs (~40 ms, 28 steps), while restoring a kept one costs ~2 ms. A
command drawn anew at every reset pays it every time; pinned commands (an evaluation's grid, a
sweep) make theirs once. One start holds ~50 kB (MjData ~29 kB, the controller ~16 kB)."""

FRAME_MODES = ("rgb_array", "depth_array")
"""Render modes whose ``render()`` returns the frame now."""
LIST_MODES = tuple(f"{mode}_list" for mode in FRAME_MODES)
"""Render modes whose ``render()`` returns the frames since the last call (Gymnasium's ``*_list``)."""
RENDER_MODES = ("human", *FRAME_MODES, *LIST_MODES)

FREE_CAMERA_KEYS = ("type", "trackbodyid", "lookat", "distance", "azimuth", "elevation", "orthographic")
"""``default_camera_config`` keys: attributes of MuJoCo's ``MjvCamera`` (as Gymnasium's MuJoCo envs take them)."""

_REWARD_WEIGHTS = "the reward terms have their own weights (success_reward, zmp_margin_weight, gap_weight, ...; see Rewards)"
MUJOCO_ENV_ARGUMENTS = {
    "model_path": "use xml_file (only the shipped assets/biped.xml)",
    "observation_space": "the observation is the task version's (task=...; see Observation Space)",
    "max_geom": "it is not configurable (the renderers' scenes hold 1000 geoms)",
    "visual_options": "it is not configurable (frames show the model's own visual settings)",
    "forward_reward_weight": _REWARD_WEIGHTS,
    "healthy_reward": _REWARD_WEIGHTS,
    "terminate_when_unhealthy": "a fall always ends the episode (tracking={'fall_pitch_rad': ..., 'fall_height_drop_m': ...} says when, fall_penalty what it costs)",
    "healthy_z_range": "use tracking={'fall_height_drop_m': ...} (the COG's drop that is a fall)",
    "healthy_angle_range": "use tracking={'fall_pitch_rad': ...} (the upper body's pitch that is a fall)",
    "exclude_current_positions_from_observation": "the observation holds no world position (the COG is relative to the stance ankle)",
    "max_episode_steps": "use time_limit_steps, or gymnasium.make(..., max_episode_steps=...), which sets it",
}
"""Arguments of Gymnasium's MuJoCo environments (``MujocoEnv``, Walker2d) this env does not take ->
what to use instead (those it takes, it takes under their names)."""


# ---------------------------------------------------------------- the environment's own parameters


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
        if self.contact_step >= self.walk_steps - 1:
            raise ValueError(
                f"EpisodeParams.contact_step ({self.contact_step}) must be < walk_steps - 1 ({self.walk_steps - 1}): "
                "the contact step must be a walking step that is not the plan's last"
            )


# ---------------------------------------------------------------- the environment


@dataclasses.dataclass(frozen=True)
class _Start:
    """The cached start of walking episodes: a snapshot and the hand's path after it."""

    snapshot: dict
    contact_step_start_s: float
    """When the contact step starts in the snapshot's plan [s]."""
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
    slides with Coulomb friction, a box with viscous resistance, (v1) the paper's bending board,
    a plate on a spring, or (v3) the world the paper names: a hinged door with a closer and maybe
    a latch, a person who holds their ground, steps back or walks away, a box that sticks before it
    slides, a wall behind a compliant pad. The analytic controller of the paper then pushes with an arm spring
    ``k_arm`` (eq. 20) and places its next foot ``l_stop`` ahead of the centre of gravity (eq. 29)
    so that it stops short of the obstacle; when the obstacle gives way it walks on while pushing
    (eqs. 31-32). The agent learns a *residual*: a correction to ``k_arm`` and ``l_stop``. A zero
    action is exactly the paper's controller, so a policy starts from the analytic baseline and
    only has to learn where it can do better.

    Every registered version (:mod:`lipm_push_env.envs.registration`) is this class with other
    defaults (the Arguments table has a column each, Version History says what each brought):

    __VERSIONS__

    ## Action Space

    ``Box(-1, 1, (n,), float32)``, n by version; the entries (each version's are those of the task
    spec's action mapping, :mod:`lipm_push_env.envs.actions`):

    __ACTIONS__

    Where the controller reads them (the task's ``residual_scope``; before contact the action has no effect):

    - ``"contact"`` (v0): the k_arm scale once, in the stop plan made at the contact update (from
      the action chosen before the contact was observed); the arm spring and each landing's
      eq. 29 keep that k_arm. The l_stop shift in every foothold planned after contact (the
      contact plan's, each landing's eq. 29 step, each push-through step).
    - ``"every_decision"`` (v1 on): the arm spring's gain is the analytic k_arm times the current
      scale at every control update; each landing's eq. 29 uses it; the shift moves every
      foothold planned after contact; and a new action while pushing re-plans the step in
      progress (the COG with the new spring and, while the swing foot has 0.4 s or more to go,
      its foothold) or the push-through step (a stop on the stance foot, once decided, keeps its plan).

    ``action_mode="direct"`` is the ablation of the residual structure (no version registers it):
    the same controller, but a0 sets k_arm itself, geometrically over ``direct_k_arm_range_n_m``,
    and a1 the distance of every foothold after contact ahead of the COG's state at touch-down,
    linearly over ``direct_l_stop_range_m``, in place of eq. 20's k_arm, eq. 29's l_stop and the
    push-through step's foothold (and, where the version has them, a2 and a3 the decisions'
    thresholds themselves); the analytic values are not used (a zero action is the middle of the
    ranges, not the paper's controller):

    __DIRECT_ACTIONS__

    An action of the wrong shape, with NaN or infinity, or outside [-1, 1] raises ValueError
    (stable-baselines3 clips its actions to the space before stepping).

    ## Observation Space

    ``Box(low, high, (n,), float32)`` with finite bounds, n = __OBSERVATION_SIZES__; each value is
    clipped into its bounds. Only what the robot itself could know enters: no obstacle kind, mass,
    friction, damping, stiffness or position, no perturbation. From v1 on the COG, its velocity and
    the force are the estimates the controller last acted on (delayed and noisy under
    randomisation), and each version's entries follow those of the one before (the column "in"
    names the task versions that have an entry):

    __OBSERVATIONS__

    v3's observation (:class:`~lipm_push_env.envs.observations.CommandObservation`) appends the
    episode's gait command to v2's: ``stride_command`` and ``step_period_command``, each mapped
    from its limits onto [-1, 1] (the paper's 0.1 m and 1.0 s are 0).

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
      distance from the robot's front surface to the obstacle: stop short of it, not far away;
    - (v3, :class:`~lipm_push_env.envs.rewards.LateRewardTerms`) ``reward_pending``: -0.05 a step
      while an obstacle that gives way has not been got past, and ``reward_late``: -5 on a "late" step.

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
    robustness sweeps), ``stride_m`` and ``step_period_s`` (the gait command, below);
    in v3 ``obstacle_kind`` also takes "door", "person", "sticking_box", "padded_wall", whose
    parameters are drawn after the gait command from their units' ranges
    (:mod:`lipm_push_env.sim.obstacles`: every kind's drawn, whatever the kind) and pinned field by
    field with ``obstacle_params`` (a mapping of the kind's parameter dataclass's fields, e.g.
    ``{"latch_nm": 0.0}`` for a door; ``info["obstacle_params"]`` holds the episode's);
    ``start_from_standing=True`` starts the episode standing instead, one
    control period after t = 0 (with no noise). Unknown keys or out-of-range values raise
    ValueError. A wall ignores mass, friction, damping and stiffness; a sliding box has Coulomb
    friction and no damping; a viscous box damping and no Coulomb friction; a board is a 2 kg
    plate on the scenario's spring, damped at 20% of critical.

    The gait the robot walks at is the ``gait`` argument's in every episode of v0-v2. With
    ``gait_command_ranges`` (a :class:`~lipm_push_env.envs.scenarios.GaitCommandRanges`, ``{}`` for
    its defaults) each reset draws a :class:`~lipm_push_env.envs.scenarios.GaitCommand` after the
    scenario and the perturbation, from
    the same ``np_random``: a stride uniformly in 0.06-0.14 m, then a step period T in 0.7-1.3 s
    (:data:`~lipm_push_env.envs.scenarios.STRIDE_LIMITS_M` and
    :data:`~lipm_push_env.envs.scenarios.STEP_PERIOD_LIMITS_S` argue the limits from the biped's
    walking). The reset options ``stride_m`` and ``step_period_s`` pin it (also without the ranges;
    a value outside the limits, or not a finite number, is a ValueError naming the option). The
    episode walks from standing on that gait: its start of steady walking is made for it and kept
    (:data:`START_CACHE_SIZE`), so the walking speed, the orbital energy at contact, the obstacle's
    place for the contact phase and the walking speed an obstacle's demand is judged at all follow
    the command; ``env.gait`` is the episode's gait and ``info["gait_command"]`` its stride and period.

    ## Episode End

    ``info["outcome"]`` is one of :data:`lipm_push_env.envs.outcomes.OUTCOMES`, decided by
    the task's rules (:mod:`lipm_push_env.envs.outcomes` holds them):

    - ``"contact"`` (v0): "stopped" (success): after the contact, on both feet, COG speed below
      ``rest_speed_m_s`` for ``rest_hold_s``; "pushed_through" (success): ``push_through_steps``
      steps after the contact while pushing a box that gives way; both terminate the episode.
    - ``"task"`` (v1, and v2 with the walk-on from a stop): what the obstacle demands
      (``info["demand"]``) comes from its physics: a viscous box, or a sliding box with ``mu m g <= give_way_fraction * f_max``, must be walked
      on; a wall, a board, or a box with ``mu m g >= f_max`` must be stopped at; in between,
      either counts. A rest as above ends the episode as "stopped" where a stop is allowed and the
      front surface is at most ``stop_gap_max_m`` from the obstacle (the hand still touches it),
      else as "stalled" (safe, no success). A walk-on is judged at the time limit:
      "pushed_through" (``truncated``) when, since contact, the robot began ``walk_on_steps``
      steps and its COG travelled ``walk_on_travel_m``, else "timeout".
    - ``"budget"`` (v3): v2's, with a time to get past what gives way
      (:class:`~lipm_push_env.envs.outcomes.BudgetRules`): an obstacle to be walked on (or that
      may be) not walked on within ``walk_on_travel_m / (0.5 v) + 1 s`` of the contact, ``v`` the
      commanded walking speed, ends as "late" (safe, no success, terminal). A door, a sticking box
      and a padded wall are judged by the force they resist with, as v2's boxes
      (:mod:`lipm_push_env.envs.obstacle_demands`); a person is yielded to: "yield" (a rest at
      them or short of them succeeds, "stopped" or "stalled"; walking on fails) or, for one who
      walks away faster than the robot, "rest_or_pass" (walking on behind them succeeds too); no
      time budget applies to a person.
    - all: "collided" when a robot geom other than the hands touches the obstacle; "fell" when
      the upper body pitches or the COG drops beyond ``TrackingParams``' limits (terminal).

    ``truncated`` at the time limit (80 env steps by default, 8 s at the default 10 Hz), with the
    outcome "timeout" where none is decided (from v1 on: or the walk-on's verdict). The time limit
    is one: Gymnasium's ``TimeLimit`` (``gymnasium.make(..., max_episode_steps=n)``, registered as
    80) and the env's own ``time_limit_steps``, the step at which the task rules judge, always
    agree. Either sets both (``max_episode_steps=40`` or ``time_limit_steps=40``: the episode is
    judged and truncated at step 40 and ``env.spec.max_episode_steps`` is 40); both given and
    different is a ValueError naming them; ``max_episode_steps=-1`` (no ``TimeLimit``) leaves the
    env's own (:func:`lipm_push_env.envs.registration.one_time_limit`).

    ``info["is_success"]`` is True exactly on a success and ``info["is_safe"]`` while there is no
    collision and no fall. ``info`` also holds the scenario (``info["scenario"]``, a dict of the
    reset options), the perturbation, the gait command, the demand, every reward term, ``zmp_margin_m``, the residual used, the contact state, the gap, the COG's travel since
    contact, the obstacle's position and the true push force from the simulator's contacts (for
    evaluation only: none of it is in the observation).

    ## Arguments

    ``gymnasium.make("lipm_push_env:__NEWEST__", **kwargs)`` (or ``"__NEWEST__"`` once
    ``lipm_push_env`` is imported; every version likewise) or ``LipmPushEnv(**kwargs)``, whose
    defaults are v0's. A kwarg the env does not take is a ValueError that names it and the
    nearest names it does take. The parameter sets (``gait``, ``servo``, ``arm``, ``sim``,
    ``tracking``, ``push``, ``scenario_ranges``, ``randomization``, ``gait_command_ranges``) take the dataclass of
    :mod:`lipm_push_env.core.params` (or :mod:`lipm_push_env.sim.randomize`, :mod:`lipm_push_env.envs.scenarios`), a mapping of its fields (YAML ``env_kwargs``) or None for
    the defaults (``randomization=None``: no randomisation; ``gait_command_ranges=None``: no gait command). ``xml_file`` can only name the
    shipped biped (``assets/biped.xml``): the simulation builds that model with the parameter
    sets applied and reads the robot by its names.

    Like Gymnasium's MuJoCo environments, ``env.unwrapped.model`` and ``env.unwrapped.data`` are
    the live ``MjModel`` and ``MjData`` (a reset copies into the same ``MjData``), and
    ``env.unwrapped.frame_skip`` is the physics steps per env step: ``dt == model.opt.timestep *
    frame_skip``. Of their arguments, ``xml_file``, ``reset_noise_scale``, ``ctrl_cost_weight``,
    ``render_mode``, ``width``, ``height``, ``camera_name``, ``camera_id`` and
    ``default_camera_config`` mean here what they mean there, and ``frame_skip`` sets
    ``control_periods_per_step`` (it must be a whole number of control periods, 10 physics steps
    by default); the others are refused with what to use instead.

    Rendering: ``"rgb_array"`` (uint8, height x width x 3) and ``"depth_array"`` (float32 OpenGL
    depth buffer) come from the model's ``side`` camera, which tracks the robot's centre of mass
    (or the view ``camera_name``, ``camera_id`` or ``default_camera_config`` chooses).
    They work headless: with ``MUJOCO_GL`` unset and no display the environment sets it to egl
    (else osmesa) before its first frame, or raises RuntimeError saying what is missing.
    ``"human"`` opens a window (``width`` x ``height``) on the same camera, drawn in the calling
    thread at each reset and step, and raises RuntimeError when there is no display.
    ``"rgb_array_list"`` and ``"depth_array_list"`` return the frames drawn since the last
    ``render()`` call: the reset's and one per step, as Gymnasium's ``RenderCollection`` makes
    them; with ``render_every_control_period=True``, one per control period instead (5 per step
    by default), for videos at the control rate: ``metadata["render_fps"]`` is then the control
    rate (50 by default), else ``1 / dt`` (10). Gymnasium's ``RecordVideo`` keeps the last frame
    of each list; :class:`lipm_push_env.envs.video.RecordVideo` records all of them.

    __ARGUMENTS__

    ## Version History

    __HISTORY__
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
        give_way_scale_max: float = ActionParams.give_way_scale_max,
        contact_threshold_scale_max: float = ActionParams.contact_threshold_scale_max,
        direct_give_way_range_m: tuple[float, float] = ActionParams.direct_give_way_range_m,
        direct_contact_threshold_range_n: tuple[float, float] = ActionParams.direct_contact_threshold_range_n,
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
        task: str | TaskSpec = "v0",
        action_mode: str = "residual",
        randomization: RandomizationRanges | Mapping[str, Any] | None = None,
        gait_command_ranges: GaitCommandRanges | Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = None,
        camera_id: int | None = None,
        default_camera_config: Mapping[str, Any] | None = None,
        render_every_control_period: bool = False,
        frame_skip: int | None = None,
        **unknown: Any,
    ):
        if unknown:
            raise ValueError(unknown_arguments_message(unknown, _argument_names()))
        arguments = {name: value for name, value in locals().items() if name not in ("self", "__class__", "unknown")}
        utils.EzPickle.__init__(self, **arguments)
        if xml_file is not None and os.path.realpath(xml_file) != os.path.realpath(asset_path()):
            raise ValueError(
                f"xml_file must be None or {asset_path()} (the shipped biped), got {xml_file!r}: "
                "the simulation builds that model with the parameter sets applied"
            )
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {render_mode!r}")
        if render_every_control_period and render_mode not in LIST_MODES:
            raise ValueError(
                f"render_every_control_period=True needs render_mode {' or '.join(map(repr, LIST_MODES))} (a frame per "
                f"control period, all of them returned by render()), got render_mode={render_mode!r}"
            )
        for name, value in (("width", width), ("height", height)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        self.task = task_spec(task)
        """The task version's spec (:class:`~lipm_push_env.envs.tasks.TaskSpec`): observation, action
        mapping, outcome rules, demand and reward."""
        self.action_mode = action_mode
        self._actions = self.task.actions[action_mode]
        self._observations = self.task.observation()
        self._rules = self.task.rules
        self.randomization = None if randomization is None else params_from(RandomizationRanges, randomization, "randomization")
        """Where each episode's perturbation is drawn from (:mod:`lipm_push_env.sim.randomize`); None: nominal."""
        self.sim_params = params_from(SimParams, sim, "sim")
        if frame_skip is not None:
            control_periods_per_step = _control_periods(frame_skip, control_periods_per_step, self.sim_params)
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
            give_way_scale_max=give_way_scale_max, contact_threshold_scale_max=contact_threshold_scale_max,
            direct_give_way_range_m=_pair(direct_give_way_range_m),
            direct_contact_threshold_range_n=_pair(direct_contact_threshold_range_n),
        )
        self.rewards = RewardParams(
            success_reward=success_reward, collision_penalty=collision_penalty, fall_penalty=fall_penalty,
            zmp_margin_weight=zmp_margin_weight, zmp_margin_scale_m=zmp_margin_scale_m, ctrl_cost_weight=ctrl_cost_weight,
            gap_weight=gap_weight, gap_target_m=gap_target_m, stall_penalty=stall_penalty,
            timeout_penalty=timeout_penalty,
        )
        self.scenario_ranges = params_from(ScenarioRanges, scenario_ranges, "scenario_ranges")
        self.base_gait = params_from(GaitParams, gait, "gait")
        """The constructor's gait: every episode's, but for the stride and step period of its command."""
        self.gait = self.base_gait
        """The current episode's gait: :attr:`base_gait` with its command's stride and step period."""
        self.gait_command_ranges = (
            None if gait_command_ranges is None else params_from(GaitCommandRanges, gait_command_ranges, "gait_command_ranges")
        )
        """Where each episode's gait command is drawn from; None: the gait's own stride and step period
        unless ``reset(options=...)`` pins them."""
        self.push = params_from(PushParams, push, "push")
        self.simulation = Simulation(
            n_steps=self.episode.walk_steps,
            gait=self.base_gait,
            servo=params_from(ServoParams, servo, "servo"),
            arm=params_from(ArmParams, arm, "arm"),
            sim=self.sim_params,
            tracking=params_from(TrackingParams, tracking, "tracking"),
            push=self.push,
            residual_scope=self.task.residual_scope,
            obstacle_units=UNIT_KINDS if self.scenario_ranges.unit_kinds else (),
        )
        self.unit_ranges = (
            {kind: unit.ranges_type() for kind, unit in OBSTACLE_UNITS.items()} if self.simulation.stage is not None else {}
        )
        """Where each hosted obstacle unit's parameters are drawn from (its kind's ranges); empty
        where the scenario ranges weight none of :data:`~lipm_push_env.envs.scenarios.UNIT_KINDS`."""
        self.obstacle_unit_params = None
        """The parameters of this episode's obstacle unit (None: the obstacle is a kind of v0-v2)."""
        self.step_s = self.dt
        """:attr:`dt` as built, for the step's own uses (a property chain into MuJoCo costs ~1 us a read) [s]."""
        self._frame_every_period = render_every_control_period
        frame_rate_hz = self.sim_params.control_rate_hz if render_every_control_period else 1.0 / self.dt
        self.metadata = {**self.metadata, "render_fps": frame_rate_hz}
        self.render_mode = render_mode
        self.width, self.height = width, height
        self._camera = render_camera(self.model, camera_name, camera_id, default_camera_config)
        self._frames: list[np.ndarray] = []
        """The frames not yet returned by render() (the ``*_list`` modes)."""
        self.action_space = spaces.Box(-1.0, 1.0, (self._actions.size,), np.float32)
        self.observation_space = self.task.observation.space()
        self.scenario: Scenario | None = None
        self.obstacle: ObstacleParams | None = None
        self.record_periods = False
        """When True, :attr:`periods` keeps each control period's (measurement, status, base x) of the last step."""
        self.periods: list[tuple[Any, Any, float]] = []
        self._starts: OrderedDict[GaitParams, _Start] = OrderedDict()
        """The cached starts of steady walking by gait (at most :data:`START_CACHE_SIZE`)."""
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
        self._contact_steps = 0
        self._renderer = None

    def follow_time_limit(self, steps: int) -> None:
        """Judge and truncate episodes after ``steps`` env steps from the next step on: the limit of
        the Gymnasium ``TimeLimit`` around the env
        (:func:`~lipm_push_env.envs.registration.one_time_limit` calls it in ``gymnasium.make``).
        The env pickles with it."""
        self.episode = dataclasses.replace(self.episode, time_limit_steps=steps)
        self._ezpickle_kwargs = {**self._ezpickle_kwargs, "time_limit_steps": steps}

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

    def _cached_start(self, gait: GaitParams) -> _Start:
        """Walk once from standing on ``gait`` (no obstacle): the snapshot ``lead_in_s`` before the
        contact step and the front x of the hand over the whole contact step; kept for the next
        episodes of that gait (:data:`START_CACHE_SIZE`)."""
        start = self._starts.get(gait)
        if start is not None:
            self._starts.move_to_end(gait)
            return start
        sim = self.simulation
        self._perturb(NOMINAL)  # the walk is the nominal robot's, whatever the last episode's was
        sim.set_gait(gait)
        sim.reset_standing()
        sim.configure_obstacle(ObstacleParams(kind="none"))
        period = 1.0 / self.sim_params.control_rate_hz
        t_step = sim.plan.steps[self.episode.contact_step].t_start_s
        start_periods = round((t_step - self.episode.lead_in_s) / period)
        if start_periods < 1:
            raise ValueError(
                f"lead_in_s ({self.episode.lead_in_s}) must leave at least one control period of walking before it: "
                f"the contact step starts at {t_step:.3f} s"
            )
        end_periods = math.ceil((t_step + gait.step_period_s) / period) + 1
        sim.run_until(start_periods * period)
        snapshot = sim.snapshot()
        times, front = [], []
        while sim.data.time < end_periods * period - 1e-9:
            sim.advance()
            times.append(sim.data.time - sim.model.opt.timestep)
            front.append(sim.hand_front_x())
        start = self._starts[gait] = _Start(snapshot, t_step, np.array(times), np.array(front))
        if len(self._starts) > START_CACHE_SIZE:
            self._starts.popitem(last=False)
        return start

    def _episode_from(self, options: Mapping[str, Any] | None):
        """(scenario, perturbation, gait, start standing) of the next episode: drawn, then pinned by ``options``."""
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
        gait = self._gait_from(options)
        return scenario, perturbation, gait, self._unit_params_from(scenario.obstacle_kind, options), bool(standing)

    def _unit_params_from(self, kind: str, options: Mapping[str, Any]):
        """The parameters of the episode's obstacle unit (None for a kind of v0-v2): every hosted
        kind's drawn, in :data:`~lipm_push_env.envs.scenarios.UNIT_KINDS` order and whatever the
        kind (after the gait command, so the older versions' draws are as they were), the
        episode's then pinned by the ``obstacle_params`` option."""
        given = options.get(UNIT_PARAMS_OPTION)
        if given is not None and not isinstance(given, Mapping):
            raise ValueError(f"reset option {UNIT_PARAMS_OPTION} must be a mapping of parameter names to values, got {given!r}")
        if not self.unit_ranges:
            if kind in UNIT_KINDS:
                raise ValueError(
                    f"obstacle_kind {kind!r} is not hosted by this env: its scenario_ranges weight none of {UNIT_KINDS} "
                    f"(LipmPush-v3 does, or give {kind}_weight > 0)"
                )
            if given is not None:
                raise ValueError(f"reset option {UNIT_PARAMS_OPTION} sets the parameters of a kind of {UNIT_KINDS}: this env hosts none")
            return None
        drawn = {unit_kind: ranges.draw(self.np_random) for unit_kind, ranges in self.unit_ranges.items()}
        if kind not in UNIT_KINDS:
            if given:
                raise ValueError(f"reset option {UNIT_PARAMS_OPTION} sets the parameters of a kind of {UNIT_KINDS}, not of a {kind!r}")
            return None
        params = drawn[kind]
        if not given:
            return params
        known = [f.name for f in dataclasses.fields(params)]
        unknown = sorted(set(given) - set(known), key=str)
        if unknown:
            raise ValueError(f"reset option {UNIT_PARAMS_OPTION}: {unknown} are not parameters of a {kind}; they are {known}")
        try:
            return params.replace(**given)
        except (TypeError, ValueError) as error:
            raise ValueError(f"reset option {UNIT_PARAMS_OPTION} for a {kind}: {error}") from None

    def _gait_from(self, options: Mapping[str, Any]) -> GaitParams:
        """The next episode's gait: :attr:`base_gait` with the command drawn from
        :attr:`gait_command_ranges` (after the scenario and the perturbation, and only where they
        are set, so that the seeds of an env without them draw as they did), then pinned by
        ``options``."""
        ranges, base = self.gait_command_ranges, self.base_gait
        pinned = any(key in options for key in GAIT_COMMAND_KEYS)
        if ranges is None and not pinned:
            return base
        if ranges is None:  # a key not pinned keeps the gait's own value
            options = {key: options.get(key, getattr(base, key)) for key in GAIT_COMMAND_KEYS}
        drawn = GaitCommand() if ranges is None else sample_gait_command(self.np_random, ranges)
        return base.replace(**pin_gait_command(drawn, options).as_options())

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        scenario, perturbation, gait, unit_params, standing = self._episode_from(options)
        start = self._cached_start(gait)
        self.gait = gait
        t_contact = start.contact_step_start_s + scenario.contact_phase * gait.step_period_s
        face_x = float(np.interp(t_contact, start.times_s, start.hand_front_x_m))
        obstacle = obstacle_params(scenario, face_x)
        unit = None if unit_params is None else (scenario.obstacle_kind, unit_params, face_x)
        sim = self.simulation
        self.controller.residual = Residual()
        if standing:
            if self.controller.gait != gait:
                sim.set_gait(gait)
            sim.reset_standing()
            sim.configure_obstacle(obstacle, unit)
            self._perturb(perturbation)
            # The controller reports its status from its first update on: run that one period.
            self._measurement = sim.advance()
        else:
            sim.restore(start.snapshot)
            sim.configure_obstacle(obstacle, unit)
            self._perturb(perturbation)
            self._add_reset_noise()
            self._measurement = sim.measure()
        self.scenario, self.obstacle, self.perturbation = scenario, obstacle, perturbation
        self.obstacle_unit_params = unit_params
        judged = (self.push.f_max_n, self.outcome_params.give_way_fraction, self.gait.walking_speed_m_s)
        # An obstacle unit's demand is its kind's rule (obstacle_demands); v0-v2's kinds the task's.
        self.demand = unit_demand(sim.obstacle_unit, *judged) if unit is not None else self.task.demand(scenario, *judged)
        self._scenario_options, self._perturbation_options = scenario.as_options(), perturbation.as_options()
        self.start_time_s = self._measurement.time_s
        self.rest_time_s = 0.0
        self.steps = 0
        self._contact_com_x = math.nan
        self._contact_steps = 0
        self.periods = []
        status = self.controller.status
        self._observations.reset(self, status)
        obs = self._observations.observe(self, self._measurement, status, self._measurement.zmp_margin_m)
        if self.render_mode in LIST_MODES:
            self._frames = [self._frame()]
        elif self.render_mode == "human":
            self.render()
        return obs, self._info(status, None, False, dict.fromkeys(REWARD_TERMS, 0.0), self._measurement.zmp_margin_m, Residual(), self.gap_m)

    def _perturb(self, perturbation) -> None:
        """Apply the episode's perturbation (nothing to do where this and the last are nominal)."""
        if perturbation != NOMINAL or self.simulation.perturbation != NOMINAL:
            self.simulation.perturb(perturbation, self.np_random)

    def sensed_force_n(self) -> float:
        """The push estimate the controller received last (0 before its first update) [N]."""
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
        residual = self._actions.residual(a, self.action_params)  # checks its shape and range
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
            if self._frame_every_period:
                self._frames.append(self._frame())
            if collided or fell:
                m = m if full else sim.measure()
                break
        self._measurement = m
        self.steps += 1
        status = self.controller.status
        if status.contact and self._contact_com_x != self._contact_com_x:
            self._contact_com_x = m.com_x_m
            self._contact_steps = self.steps
        gap = self.gap_m  # read once: the outcome, the reward and the info use it
        outcome, facts = self._outcome(status, m, collided, fell, gap)
        success = self._rules.success(outcome, self.demand)
        truncated = self._rules.truncated(outcome, facts)  # judged at the time limit, which cuts the episode
        terms = self.task.reward(outcome, success, margin, a, gap, self.rewards, facts=facts)
        obs = self._observations.observe(self, m, status, margin)
        if self.render_mode == "human":
            self.render()
        elif self.render_mode in LIST_MODES and not self._frame_every_period:
            self._frames.append(self._frame())
        terminated = outcome is not None and not truncated
        return obs, sum(terms.values()), terminated, truncated, self._info(status, outcome, success, terms, margin, residual, gap)

    @property
    def travel_since_contact_m(self) -> float:
        """Forward travel of the COG since the end of the env step in which the hand first felt the
        obstacle (0 before contact) [m]."""
        if self._contact_com_x != self._contact_com_x:
            return 0.0
        return self._measurement.com_x_m - self._contact_com_x

    @property
    def time_since_contact_s(self) -> float:
        """Time since the end of the env step in which the hand first felt the obstacle (0 before contact) [s]."""
        if self._contact_com_x != self._contact_com_x:
            return 0.0
        return (self.steps - self._contact_steps) * self.step_s

    def _outcome(self, status, m, collided: bool, fell: bool, gap_m: float) -> tuple[str | None, StepFacts]:
        """The outcome of the episode at this step under the task's rules (None while it goes on),
        and the facts it was judged by."""
        pushing_through = status.mode is Mode.PUSH_THROUGH
        resting = outcomes.at_rest(status.contact, status.support == DOUBLE, pushing_through, m.com_vx_m_s, self.outcome_params)
        self.rest_time_s = self.rest_time_s + self.step_s if resting else 0.0
        facts = StepFacts(
            collided, fell, self.rest_time_s, pushing_through, bool(status.contact), status.steps_since_contact,
            self.travel_since_contact_m, gap_m, self.demand, self.steps >= self.episode.time_limit_steps,
            self.time_since_contact_s,
            self.gait.walking_speed_m_s,
        )
        return self._rules.outcome(facts, self.outcome_params), facts

    def energies(self, measurement, status) -> tuple[float, float]:
        """:func:`~lipm_push_env.control.controller.orbital_energies` of a measurement under a status, for this robot."""
        return orbital_energies(
            status, measurement.com_x_m, measurement.com_vx_m_s, self.gait.cog_height_m, self.simulation.biped.robot_mass_kg
        )

    @property
    def gap_m(self) -> float:
        """Distance from the robot's front surface to the obstacle's face now (negative: inside it)."""
        return self._measurement.obstacle_x_m - self.simulation.front_surface_x()

    def _info(
        self, status, outcome: str | None, success: bool, terms: dict[str, float], margin: float, residual: Residual,
        gap_m: float,
    ) -> dict[str, Any]:
        m = self._measurement
        info = {
            "is_success": success,
            "is_safe": outcomes.is_safe(outcome),
            "outcome": outcome or TIMEOUT,
            "demand": self.demand,
            "scenario": dict(self._scenario_options),
            "perturbation": dict(self._perturbation_options),
            "gait_command": {key: getattr(self.gait, key) for key in GAIT_COMMAND_KEYS},
            "travel_since_contact_m": self.travel_since_contact_m,
            **terms,
            "zmp_margin_m": margin,
            "time_s": m.time_s - self.start_time_s,
            "mode": status.mode.value,
            "contact": bool(status.contact),
            "k_arm_scale": residual.k_arm_scale,
            "l_stop_shift_m": residual.l_stop_shift_m,
            "gap_m": gap_m,
            "obstacle_x_m": m.obstacle_x_m,
            "push_force_est_n": m.push_force_est_n,
            "push_force_true_n": m.push_force_true_n,
        }
        if self.unit_ranges:
            params = self.obstacle_unit_params
            info[UNIT_PARAMS_OPTION] = {} if params is None else dataclasses.asdict(params)
        return info

    # -- rendering ----------------------------------------------------------------------------

    def render(self):
        """The frame now ("rgb_array", "depth_array"), the frames since the last call (the ``*_list``
        modes: one per env step and the reset's, or one per control period with
        ``render_every_control_period``), or None after drawing the window ("human")."""
        if self.render_mode is None:
            gym.logger.warn(
                f"render() was called without a render_mode: pass render_mode= one of {RENDER_MODES} "
                f'to gymnasium.make("{ENV_ID}", render_mode=...)'
            )
            return None
        if self.render_mode in LIST_MODES:
            frames, self._frames = self._frames, []
            return frames
        return self._frame()

    def _frame(self):
        """Draw the simulation's state now (the renderer made at the first frame)."""
        if self._renderer is None:
            model = self.simulation.model
            if self.render_mode == "human":
                self._renderer = WindowRenderer(model, self._camera, self.width, self.height)
            else:
                depth = self.render_mode.startswith("depth")
                self._renderer = OffscreenRenderer(model, self.width, self.height, self._camera, depth=depth)
        return self._renderer.render(self.simulation.data)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


def _argument_names() -> tuple[str, ...]:
    """The constructor's keyword arguments."""
    parameters = inspect.signature(LipmPushEnv.__init__).parameters.values()
    return tuple(p.name for p in parameters if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD and p.name != "self")


def unknown_arguments_message(unknown: Mapping[str, Any], names: tuple[str, ...]) -> str:
    """What is wrong with kwargs the env does not take: each by name, with the nearest of ``names``
    (difflib) or, for an argument of Gymnasium's MuJoCo environments, what to use instead."""

    def hint(name: str) -> str:
        if name in MUJOCO_ENV_ARGUMENTS:
            return f"a MujocoEnv argument that LipmPushEnv does not take: {MUJOCO_ENV_ARGUMENTS[name]}"
        near = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
        return f"did you mean {' or '.join(map(repr, near))}?" if near else "no argument has a similar name"

    listed = "; ".join(f"{name!r} ({hint(name)})" for name in sorted(unknown))
    return f"LipmPushEnv got unknown argument(s) {listed}; its arguments are in help(LipmPushEnv) under Arguments"


def _control_periods(frame_skip: Any, control_periods_per_step: int, sim: SimParams) -> int:
    """The control periods per env step that ``frame_skip`` (MujocoEnv's physics steps per env step) makes."""
    per_period = sim.steps_per_control
    if isinstance(frame_skip, bool) or not isinstance(frame_skip, int) or frame_skip < per_period or frame_skip % per_period:
        raise ValueError(
            f"frame_skip (physics steps per env step) must be a whole number of control periods of {per_period} "
            f"physics steps (sim timestep {sim.timestep_s} s, control at {sim.control_rate_hz} Hz), got {frame_skip!r}: "
            f"frame_skip={per_period * EpisodeParams.control_periods_per_step} is control_periods_per_step="
            f"{EpisodeParams.control_periods_per_step}"
        )
    periods = frame_skip // per_period
    if control_periods_per_step not in (periods, EpisodeParams.control_periods_per_step):
        raise ValueError(
            f"frame_skip={frame_skip} ({periods} control periods) and control_periods_per_step="
            f"{control_periods_per_step} disagree: give one of them"
        )
    return periods


def render_camera(
    model: mujoco.MjModel, camera_name: str | None, camera_id: int | None, config: Mapping[str, Any] | None
) -> str | mujoco.MjvCamera:
    """The view the env renders, as Gymnasium's MuJoCo environments choose it: the model's camera
    ``camera_name`` or ``camera_id``, or (``camera_id=-1`` or a ``default_camera_config``) a free
    camera with the config's ``MjvCamera`` attributes; by default the ``side`` camera, which
    tracks the robot's centre of mass."""
    cameras = tuple(model.camera(i).name for i in range(model.ncam))
    if camera_name is not None and camera_id is not None:
        raise ValueError(f"give camera_name or camera_id, not both (got {camera_name!r} and {camera_id!r})")
    if camera_name is not None and camera_name not in cameras:
        raise ValueError(f"camera_name must be one of the model's cameras {cameras}, got {camera_name!r}")
    if camera_id is not None and (isinstance(camera_id, bool) or not isinstance(camera_id, int) or not -1 <= camera_id < len(cameras)):
        raise ValueError(f"camera_id must be -1 (the free camera) or one of 0-{len(cameras) - 1} ({cameras}), got {camera_id!r}")
    if config is not None and (camera_name is not None or (camera_id is not None and camera_id != -1)):
        raise ValueError("default_camera_config sets the free camera: give camera_id=-1 or no camera_name/camera_id with it")
    if config is None and camera_id != -1:
        return camera_name or (CAMERA if camera_id is None else cameras[camera_id])
    config = dict(config or {})
    unknown = sorted(set(config) - set(FREE_CAMERA_KEYS))
    if unknown:
        raise ValueError(f"default_camera_config: unknown key(s) {unknown}; the keys are {FREE_CAMERA_KEYS}")
    camera = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(model, camera)
    if "trackbodyid" in config and "type" not in config:
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    for key, value in config.items():
        if key == "lookat":
            camera.lookat[:] = value
        else:
            setattr(camera, key, value)
    return camera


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
    ("task", "'v0'", f"the task version: a name of lipm_push_env.envs.tasks.TASKS {tuple(TASKS)} or a TaskSpec: observation, action mapping, outcome rules, residual scope, demand, reward"),
    ("action_mode", "'residual'", "'residual' (corrections to the analytic controller) or 'direct' (the action sets k_arm and l_stop; see Action Space)"),
    ("randomization", "None", "RandomizationRanges of lipm_push_env.sim.randomize, or None for the nominal robot"),
    ("gait_command_ranges", "None", "GaitCommandRanges of lipm_push_env.envs.scenarios: each episode's stride and step period drawn over them; None: the gait's own (see Starting State)"),
)


def _arguments_table() -> str:
    """Every kwarg with its default in each registered version (the class's, updated by the version's kwargs)."""

    def row(name: str, default: str, doc: str) -> tuple[str, ...]:
        return (name, *(repr(kwargs[name]) if name in kwargs else default for kwargs in VERSIONS.values()), doc)

    rows = [row("xml_file", "None", "None or the path of the shipped assets/biped.xml")]
    for cls in (EpisodeParams, OutcomeParams, ActionParams, RewardParams):
        rows += [row(f.name, repr(f.default), f.metadata["doc"]) for f in dataclasses.fields(cls)]
    rows += [row(name, "None", doc) for name, doc in _GROUPS]
    rows += [row(name, default, doc) for name, default, doc in _CHOICES]
    rows += [
        row("render_mode", "None", f"one of {RENDER_MODES} or None (see Rendering)"),
        row("width, height", "480, 480", "image size of the rendered frames [pixels]"),
        row("camera_name, camera_id", "None, None", f"the model's camera to render from ({CAMERA!r}, id 0, by default), or camera_id=-1 for the free camera"),
        row("default_camera_config", "None", f"the free camera's MjvCamera attributes {FREE_CAMERA_KEYS}: a dict, as in Gymnasium's MuJoCo envs"),
        row("render_every_control_period", "False", "the '*_list' modes: a frame per control period instead of per env step; render_fps is the control rate"),
        row("frame_skip", "None", "physics steps per env step, MujocoEnv's name: a whole number of control periods (50 is control_periods_per_step=5)"),
    ]
    header = ("argument", *(f"{env_id.rsplit('-', 1)[1]} default" for env_id in VERSIONS), "meaning")
    return _table(header, rows)


def _observations_table() -> str:
    """Every entry of every task version's observation, in the order of the longest, with the versions that have it."""
    longest = max((spec.observation.entries for spec in TASKS.values()), key=len)
    rows = []
    for i, e in enumerate(longest):
        versions = ", ".join(name for name, spec in TASKS.items() if spec.observation.entries[i : i + 1] == (e,))
        rows.append((str(i), e.name, f"[{e.low:g}, {e.high:g}]", versions, e.doc))
    return _table(("index", "name", "bounds", "in", "meaning"), rows)


def _version(env_id: str) -> str:
    """The short name of a registered id: "v2" of "LipmPush-v2"."""
    return env_id.rsplit("-", 1)[1]


def _registered_tasks() -> dict[str, TaskSpec]:
    """Each registered id -> the task spec it plays (its ``task`` kwarg, else the class's default)."""
    default = inspect.signature(LipmPushEnv.__init__).parameters["task"].default
    return {env_id: task_spec(kwargs.get("task", default)) for env_id, kwargs in VERSIONS.items()}


def _versions_table() -> str:
    """A row per registered version: its task spec and what the spec chooses."""
    rows = [
        (f"``{env_id}``", spec.name, str(spec.actions["residual"].size), str(len(spec.observation.entries)),
         f'"{spec.residual_scope}"', type(spec.rules).__name__)
        for env_id, spec in _registered_tasks().items()
    ]
    return _table(("version", "task", "action entries", "observation entries", "residual read at", "outcome rules"), rows)


def _actions_tables(mode: str) -> str:
    """A table per action mapping that the registered versions use under ``action_mode=mode``,
    headed by those versions and its Box."""
    versions: dict[Any, list[str]] = {}
    for env_id, spec in _registered_tasks().items():
        versions.setdefault(spec.actions[mode], []).append(f"``{env_id}``")
    blocks = [
        f"{', '.join(ids)}: ``Box(-1, 1, ({mapping.size},), float32)``\n\n    "
        + _table(("index", "action", "maps to"), [(str(i), e.name, e.doc) for i, e in enumerate(mapping.entries)])
        for mapping, ids in versions.items()
    ]
    return "\n\n    ".join(blocks)


def _observation_sizes() -> str:
    """Each registered version's observation length: "22 (v0), 27 (v1), ..."."""
    return ", ".join(f"{len(spec.observation.entries)} ({_version(env_id)})" for env_id, spec in _registered_tasks().items())


def _history() -> str:
    """Version History, newest first (:data:`~lipm_push_env.envs.registration.HISTORY`)."""
    return "\n    ".join(f"- {_version(env_id)}: {HISTORY[env_id]}" for env_id in reversed(VERSIONS))


_GENERATED = {
    "__VERSIONS__": _versions_table,
    "__ACTIONS__": lambda: _actions_tables("residual"),
    "__DIRECT_ACTIONS__": lambda: _actions_tables("direct"),
    "__OBSERVATION_SIZES__": _observation_sizes,
    "__OBSERVATIONS__": _observations_table,
    "__ARGUMENTS__": _arguments_table,
    "__NEWEST__": lambda: list(VERSIONS)[-1],
    "__HISTORY__": _history,
}
"""The class docstring's placeholders -> what fills them, from the registrations and the task specs."""

for _placeholder, _fill in _GENERATED.items():
    LipmPushEnv.__doc__ = LipmPushEnv.__doc__.replace(_placeholder, _fill())
