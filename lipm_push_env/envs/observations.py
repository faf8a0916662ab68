"""What the agent observes: the entries of each task version's observation vector and how an env
step builds them.

Only what the robot itself could know enters: no obstacle kind, mass, friction, damping, stiffness
or position, no perturbation. Every value is clipped into its entry's bounds (which are finite, so
Gymnasium's checker has nothing to warn about), NaN to 0, and rounded to float32.

An :class:`ObservationSet` is one version's observation: its :attr:`~ObservationSet.entries`
(name, bounds, meaning: the env's docstring tables are built from them), the observation space,
and :meth:`~ObservationSet.observe`, which an env step calls with what the robot measured and
the controller's status. :class:`BaseObservation` is v0's (:data:`OBSERVATIONS`);
:class:`ResponseObservation` is v1's: the estimates as the robot sensed them and how the obstacle
responds to the push (:data:`RESPONSE_OBSERVATIONS`); :class:`DecisionObservation` v2's, with the
decisions' force and thresholds; :class:`CommandObservation`, v3's (no other registered
one uses it), v2's with the episode's gait command.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from gymnasium import spaces

from lipm_push_env.control.controller import Mode
from lipm_push_env.control.gait import DOUBLE
from lipm_push_env.sim.simulation import with_sensed_estimates

from .scenarios import STEP_PERIOD_LIMITS_S, STRIDE_LIMITS_M


@dataclasses.dataclass(frozen=True)
class ObservationEntry:
    """One entry of an observation vector: its name, bounds and meaning (with units)."""

    name: str
    low: float
    high: float
    doc: str


MODES = (Mode.WALK, Mode.PUSH, Mode.PUSH_THROUGH, Mode.STAND)
"""The controller's modes in the order of the observation's one-hot entries."""
_ONE_HOT = tuple(tuple(float(mode is m) for m in MODES) for mode in MODES)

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
    *(ObservationEntry(f"mode_{m.value}", 0.0, 1.0, f"1 in the controller's {m.name} mode, else 0 (one-hot)") for m in MODES),
)
"""The entries of v0's observation vector, in order (v1's first 22)."""

RESPONSE_OBSERVATIONS = (
    ObservationEntry("push_force_rate_n_s", -500.0, 500.0, "change of the estimated push over the last env step, per second [N/s]"),
    ObservationEntry("hand_travel_m", -0.5, 2.0, "world x travel of the front of the hand since contact, 0 before it [m]"),
    ObservationEntry("hand_speed_m_s", -1.0, 1.0, "world x speed of the front of the hand over the last env step [m/s]"),
    ObservationEntry("plan_l_stop_m", -1.0, 1.0, "the analytic l_stop of eq. 29 in the current plan (the contact's, a landing's or a re-plan's), 0 without one [m]"),
    ObservationEntry("plan_l_stop_used_m", -1.0, 1.0, "that l_stop after the residual [m]"),
)
"""The entries v1 appends: how the obstacle responds to the push, and the analytic controller's
current decision."""


def clipped(values: list, low: list, high: list) -> np.ndarray:
    """``values`` clipped into ``[low, high]`` entry by entry as float64, NaN to 0, then rounded to
    float32 (in Python: for ~30 values cheaper than numpy's clip, and it keeps -0.0 as it is)."""
    return np.array(
        [0.0 if math.isnan(v) else (lo if v < lo else (hi if v > hi else v)) for v, lo, hi in zip(values, low, high)],
        dtype=np.float32,
    )


def base_values(measurement, status, energies: tuple[float, float], cog_z_m: float, zmp_margin_m: float) -> list:
    """The entries of :data:`OBSERVATIONS`, not yet clipped, from a
    :class:`~lipm_push_env.sim.simulation.Measurement`, a
    :class:`~lipm_push_env.control.controller.ControllerStatus` and its
    :func:`~lipm_push_env.control.controller.orbital_energies`; ``zmp_margin_m`` is the step's
    smallest margin (the measurement holds only its last period's)."""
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
        *_ONE_HOT[MODES.index(status.mode)],
    ]


class ObservationSet:
    """One task version's observation: its entries, its space and how a step builds it.

    A new instance serves one env (a subclass may keep what it needs from the previous step);
    :meth:`reset` starts an episode, :meth:`observe` builds the vector of a step. Each entry is
    clipped into its bounds as float32 has them (the space's), so the vector always lies in the space.
    """

    entries: tuple[ObservationEntry, ...] = ()

    def __init__(self) -> None:
        low, high = self.bounds()
        self._low, self._high = low.astype(np.float64).tolist(), high.astype(np.float64).tolist()

    @classmethod
    def bounds(cls) -> tuple[np.ndarray, np.ndarray]:
        """The entries' (low, high) bounds as float32 arrays."""
        return (np.array([e.low for e in cls.entries], np.float32), np.array([e.high for e in cls.entries], np.float32))

    @classmethod
    def space(cls) -> spaces.Box:
        """The observation space: a float32 Box over the entries' bounds."""
        return spaces.Box(*cls.bounds(), dtype=np.float32)

    def reset(self, env, status) -> None:
        """Start an episode (``status``: the controller's at the reset)."""

    def values(self, env, measurement, status, zmp_margin_m: float) -> list:
        """The entries of a step, not yet clipped."""
        raise NotImplementedError

    def observe(self, env, measurement, status, zmp_margin_m: float) -> np.ndarray:
        """The observation of a step of ``env`` (a :class:`~lipm_push_env.envs.env.LipmPushEnv`):
        its measurement, the controller's status and the step's smallest ZMP margin."""
        return clipped(self.values(env, measurement, status, zmp_margin_m), self._low, self._high)


class BaseObservation(ObservationSet):
    """v0's observation (:data:`OBSERVATIONS`): the COG as measured, the gait's phase, the contact,
    the force estimate, the hand, the analytic and used k_arm and l_stop, the orbital energies, the
    ZMP margin and the controller's mode."""

    entries = OBSERVATIONS

    def values(self, env, measurement, status, zmp_margin_m: float) -> list:
        return base_values(measurement, status, env.energies(measurement, status), env.controller.cog_z_m, zmp_margin_m)


class ResponseObservation(ObservationSet):
    """v1's observation: :data:`OBSERVATIONS` with the COG, its velocity and the force as the robot
    sensed them (delayed, noisy: what its controller acted on last), then
    :data:`RESPONSE_OBSERVATIONS` (the force's rate and the hand's travel and speed over the last
    env step, and the current plan's l_stop)."""

    entries = OBSERVATIONS + RESPONSE_OBSERVATIONS

    def __init__(self) -> None:
        super().__init__()
        self._previous_force = self._previous_hand = math.nan

    def reset(self, env, status) -> None:
        self._previous_force, self._previous_hand = env.sensed_force_n(), status.hand_front_x_m

    def values(self, env, measurement, status, zmp_margin_m: float) -> list:
        sensed = env.simulation.sensed
        if sensed is not None:
            measurement = with_sensed_estimates(measurement, sensed)
        base = base_values(measurement, status, env.energies(measurement, status), env.controller.cog_z_m, zmp_margin_m)
        force, hand = measurement.push_force_est_n, status.hand_front_x_m
        travel = hand - status.contact_hand_x_m if status.contact else 0.0
        step_s = env.step_s
        rate = (force - self._previous_force) / step_s if env.steps else 0.0
        speed = (hand - self._previous_hand) / step_s if env.steps else 0.0
        self._previous_force, self._previous_hand = force, hand
        return base + response_values(rate, travel, speed, status)


def response_values(force_rate_n_s: float, hand_travel_m: float, hand_speed_m_s: float, status) -> list:
    """The entries of :data:`RESPONSE_OBSERVATIONS`, not yet clipped."""
    return [force_rate_n_s, hand_travel_m, hand_speed_m_s, status.plan_l_stop_m, status.plan_l_stop_used_m]


DECISION_OBSERVATIONS = (
    ObservationEntry("push_force_tared_n", -50.0, 50.0, "the sensed push estimate less the controller's tare, the force its decisions read [N]"),
    ObservationEntry("force_noise_n", 0.0, 5.0, "the estimate's noise the tare has measured before contact (its running standard deviation) [N]"),
    ObservationEntry("contact_threshold_n", 0.0, 40.0, "the contact detector's threshold now, after the residual [N]"),
    ObservationEntry("give_way_threshold_m", 0.0, 0.5, "the give-way threshold now (the hand's travel past the touch), after the residual [m]"),
)
"""The entries v2 appends: the force the controller's decisions read and the thresholds they use."""


class DecisionObservation(ResponseObservation):
    """v2's observation: v1's (:class:`ResponseObservation`), then :data:`DECISION_OBSERVATIONS`."""

    entries = ResponseObservation.entries + DECISION_OBSERVATIONS

    def values(self, env, measurement, status, zmp_margin_m: float) -> list:
        controller = env.controller
        tared = env.sensed_force_n() - controller.force_tare_n
        return super().values(env, measurement, status, zmp_margin_m) + [
            tared, controller.force_noise_n, controller.contact_threshold_n, controller.give_way_threshold_m,
        ]


def _normalised(value: float, limits: tuple[float, float]) -> float:
    """``value`` mapped linearly from ``limits`` onto [-1, 1]."""
    low, high = limits
    return (2.0 * value - (low + high)) / (high - low)


COMMAND_OBSERVATIONS = (
    ObservationEntry(
        "stride_command", -1.0, 1.0,
        f"the episode's commanded stride, -1 at {STRIDE_LIMITS_M[0]:g} m to +1 at {STRIDE_LIMITS_M[1]:g} m (the paper's 0.1 m is 0)",
    ),
    ObservationEntry(
        "step_period_command", -1.0, 1.0,
        f"the episode's commanded step period T, -1 at {STEP_PERIOD_LIMITS_S[0]:g} s to +1 at {STEP_PERIOD_LIMITS_S[1]:g} s (the paper's 1.0 s is 0)",
    ),
)
"""The entries :class:`CommandObservation` appends: the gait command
(:class:`~lipm_push_env.envs.scenarios.GaitCommand`), each over its limits."""


class CommandObservation(DecisionObservation):
    """v2's observation (:class:`DecisionObservation`), then :data:`COMMAND_OBSERVATIONS`: what the
    robot was asked to walk at, which sets its orbital energy at contact and the time its stop
    decision has. ``LipmPush-v3``'s, with ``gait_command_ranges`` set."""

    entries = DecisionObservation.entries + COMMAND_OBSERVATIONS

    def values(self, env, measurement, status, zmp_margin_m: float) -> list:
        gait = env.gait
        return super().values(env, measurement, status, zmp_margin_m) + [
            _normalised(gait.stride_m, STRIDE_LIMITS_M), _normalised(gait.step_period_s, STEP_PERIOD_LIMITS_S),
        ]
