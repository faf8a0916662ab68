"""Domain randomisation: the robot's physics and its sensing, drawn per episode and applied in one place.

:class:`RandomizationRanges` (the env's ``randomization=`` group) holds a (low, high) range for
every perturbation; :func:`draw` takes one :class:`Perturbation` from the env's ``np_random``;
:func:`apply_physics` puts its physical part into the MuJoCo model; :class:`Sensing` sits between
the simulation and the controller and turns what the simulator knows into what the robot
measures. :data:`NOMINAL` (every scale 1, no delay, no noise, no bias) reproduces the
unrandomised robot exactly: ``LipmPush-v0`` has no randomisation at all.

The ranges, and why (defaults of :class:`RandomizationRanges`; ``LipmPush-v1`` draws from them):

======================================  ===============  =====================================================
perturbation                            range            physical argument
======================================  ===============  =====================================================
``robot_mass_scale``                    0.9 - 1.1        every link's mass and inertia scaled together:
                                                         batteries, cables, covers and payloads make a built
                                                         robot ~10% off its CAD masses. The controller and
                                                         the observer keep the nominal model (35.6 kg).
``floor_friction``                      0.5 - 1.2        Coulomb friction of the soles on the floor: rubber
                                                         on polished or dusty floors (~0.5) to rubber on
                                                         concrete or carpet (~1.2).
``servo_strength``                      0.85 - 1.15      gains and torque limits of the leg servos: motor
                                                         constants and supply voltage vary by ~15%.
``control_delay_s``                     0 - 0.04 s       age of the state and force estimates when the
                                                         controller decides: estimation and communication
                                                         latency of humanoid control stacks is 5-40 ms. In
                                                         whole control periods (0, 20 or 40 ms at 50 Hz).
``force_noise_std_n``                   0 - 0.1 N        white noise on the force estimate, per update: the
                                                         observer's own error while walking is ~0.01 N, and
                                                         the contact threshold (0.5 N) must stay 4 sigma
                                                         above noise plus bias, or walking reads as contact.
``force_bias_n``                        -0.1 - 0.1 N     the offset left after taring the estimate (the
                                                         paper's estimate showed one): a few percent of the
                                                         arm's torque-sensing accuracy.
``com_noise_std_m``                     0 - 3 mm         error of the kinematic COM estimate (link masses
                                                         and joint offsets): a few millimetres.
``com_velocity_noise_std_m_s``          0 - 0.02 m/s     the COM velocity from differentiated encoders.
======================================  ===============  =====================================================

``LipmPush-v2`` draws the robot as the paper's was (its registration's ``randomization``,
:data:`lipm_push_env.envs.registration.V2_RANDOMIZATION`), wider where the paper and the hardware say so:

======================================  ===============  =====================================================
perturbation                            v2's range       physical argument
======================================  ===============  =====================================================
``force_bias_n``                        -3 - 3 N         the estimate's offset before any tare: the paper's
                                                         estimate showed one (section 5, Fig. 10) against a
                                                         push of ~5 N; estimates from joint torques or motor
                                                         currents carry offsets of 10-20% of their range
                                                         from friction, gear losses and model error, and
                                                         15 N arms make that 1.5-3 N.
``force_noise_std_n``                   0 - 0.8 N        the estimate's white noise at the 50 Hz control
                                                         rate, up to ~5% of f_max: differentiated encoders
                                                         and current ripple, low-pass filtered once.
``robot_mass_scale``                    0.85 - 1.15      the model's mass error: a built humanoid's links
                                                         are 10-20% off their CAD masses (batteries,
                                                         cables, covers); the controller keeps the nominal.
======================================  ===============  =====================================================

v2's controller tares the offset while it walks free and sets its contact threshold from the noise
it measures (:class:`~lipm_push_env.core.params.PushParams`' ``tare`` and ``noise_sigmas``), as a
robot with such an estimate must; v1's fixed 0.5 N threshold fires on such an estimate while the
robot still walks free.

The sensing over the episode (:data:`lipm_push_env.envs.registration.V3_SENSING`, v3's beside
v2's group): the estimate's error changes while the episode runs. Off by default (the ranges one
value, :data:`DRAWN_ONLY_WHERE_WIDE`), so v0-v2 draw and run as they were.

======================================  ===============  =====================================================
perturbation                            v3's range       physical argument
======================================  ===============  =====================================================
``force_drift_n_s``                     -0.05 - 0.05     a ramp of the offset from the sensing's first update:
                                        N/s              the tare follows it while the robot walks free (its
                                                         running mean lags by ~rate x 0.4 s), then freezes at
                                                         the contact, and the tared push is off by the rate
                                                         times the time since. Estimates from joint torques
                                                         drift as the motors and gears warm: greased gear
                                                         friction falls by tens of percent, magnets lose
                                                         ~0.1%/K of torque constant, windings gain 0.4%/K of
                                                         resistance, over minutes; v2's 1.5-3 N offset moving
                                                         by a fifth in a minute or two of warm-up is
                                                         ~0.005 N/s. The bound, 0.4 N over an 8 s episode
                                                         (under the 0.5 N contact threshold), is a choice: a
                                                         cold start whose small arm servos heat within seconds
                                                         of a hard push. A ramp, not a random walk: thermal
                                                         time constants of minutes make the drift monotone
                                                         within 8 s, and it costs one number per episode.
``impact_spike_n``                      0 - 4 N          a pulse on the estimate from the update that first
                                                         sees a hand touch the obstacle (the physics'
                                                         contacts, not the controller's detector): the impact
                                                         impulse is m v, the arm tip's effective mass along x
                                                         (0.46 kg in the model at the touch) times the hand's
                                                         speed (up to the walk's 0.1 m/s): ~0.05 N s. Through
                                                         the observer's 10 ms low-pass, a contact shorter than
                                                         that peaks at m v / 10 ms ~ 4.6 N and decays; the
                                                         50 Hz update samples it at a random phase, on average
                                                         at 0.43 of the peak. The simulated hand reaches a
                                                         wall at 0.01-0.04 m/s (the arm slows it), and the
                                                         true push and the estimate read ~0.8 N at the touch:
                                                         the pulse is a faster, stiffer impact's, on top.
``impact_time_constant_s``              0.01 - 0.04 s    the pulse's decay: the filter's 10 ms, longer where
                                                         the arm's servos and structure ring or the hand
                                                         bounces (a choice; ~10-20 Hz servo bandwidths).
``control_delay_s``                     0 - 0.04 s       already drawn per episode by v1 and v2 (above): the
                                                         servo bus and estimation latency of small humanoids,
                                                         in whole periods, as a controller sampling at 50 Hz
                                                         reads the newest sample that has arrived.
======================================  ===============  =====================================================

What each one acts on: the masses, friction and servo strength change the physics
(:func:`apply_physics`); the delay, noise, bias, drift and impact pulse change only what the
controller (and the agent's observation) receives (:class:`Sensing`). Joint angles and velocities
reach the controller undelayed and exact, as they would from joint servo loops running at the
physics rate; the COM and force estimates are the delayed, noisy ones.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from lipm_push_env.control.controller import RobotState
from lipm_push_env.core.params import Params, RangeParams, bounded
from lipm_push_env.robot.model import Biped
from lipm_push_env.robot.names import FLOOR_GEOM, LEG_ACTUATORS, SIDES, sole_geom


@dataclasses.dataclass(frozen=True)
class Perturbation(Params):
    """One episode's perturbations; the field names are ``reset(options=...)`` keys (see the module docstring)."""

    robot_mass_scale: float = bounded(1.0, gt=0, doc="factor on every robot link's mass and inertia")
    floor_friction: float = bounded(1.0, gt=0, doc="Coulomb friction of the soles on the floor")
    servo_strength: float = bounded(1.0, gt=0, doc="factor on the leg servos' gains and torque limits")
    control_delay_s: float = bounded(0.0, ge=0, le=1.0, doc="age of the state and force estimates the controller acts on, a whole number of control periods [s]")
    force_noise_std_n: float = bounded(0.0, ge=0, doc="standard deviation of the white noise on the force estimate [N]")
    force_bias_n: float = bounded(0.0, doc="offset of the force estimate [N]")
    com_noise_std_m: float = bounded(0.0, ge=0, doc="standard deviation of the noise on the COM position estimate [m]")
    com_velocity_noise_std_m_s: float = bounded(0.0, ge=0, doc="standard deviation of the noise on the COM velocity estimate [m/s]")
    force_drift_n_s: float = bounded(0.0, doc="rate at which the force estimate's offset changes from the sensing's first update on, a ramp [N/s]")
    impact_spike_n: float = bounded(0.0, ge=0, doc="height of the pulse added to the force estimate when a hand first touches the obstacle [N]")
    impact_time_constant_s: float = bounded(0.02, gt=0, doc="time constant of that pulse's exponential decay [s]")

    def as_options(self) -> dict[str, float]:
        """The perturbation as ``reset(options=...)`` takes it."""
        return dataclasses.asdict(self)

    def delay_periods(self, period_s: float) -> int:
        """The delay in control periods; ValueError where it is not a whole number of them."""
        periods = self.control_delay_s / period_s
        if abs(periods - round(periods)) > 1e-6:
            raise ValueError(
                f"control_delay_s must be a whole number of control periods of {period_s:g} s, got {self.control_delay_s!r}"
            )
        return round(periods)

    @property
    def senses_exactly(self) -> bool:
        """No delay, noise, bias, drift or impact spike, and the nominal model's dynamics: the robot
        senses what the simulator has."""
        return (
            self.control_delay_s == 0 and self.force_noise_std_n == 0 and self.force_bias_n == 0
            and self.com_noise_std_m == 0 and self.com_velocity_noise_std_m_s == 0 and self.robot_mass_scale == 1
            and self.force_drift_n_s == 0 and self.impact_spike_n == 0
        )


NOMINAL = Perturbation()
PERTURBATION_KEYS = tuple(f.name for f in dataclasses.fields(Perturbation))
"""The reset options of :class:`Perturbation`, in field order."""


@dataclasses.dataclass(frozen=True)
class RandomizationRanges(RangeParams):
    """(low, high) of each :class:`Perturbation` field, drawn uniformly at every reset (see the module docstring)."""

    robot_mass_scale_range: tuple[float, float] = bounded((0.9, 1.1), gt=0, doc="factor on every robot link's mass and inertia")
    floor_friction_range: tuple[float, float] = bounded((0.5, 1.2), gt=0, doc="Coulomb friction of the soles on the floor")
    servo_strength_range: tuple[float, float] = bounded((0.85, 1.15), gt=0, doc="factor on the leg servos' gains and torque limits")
    control_delay_range_s: tuple[float, float] = bounded((0.0, 0.04), ge=0, le=1.0, doc="delay of the estimates, drawn uniformly among the whole control periods inside [s]")
    force_noise_std_range_n: tuple[float, float] = bounded((0.0, 0.1), ge=0, doc="white noise on the force estimate [N]")
    force_bias_range_n: tuple[float, float] = bounded((-0.1, 0.1), doc="offset of the force estimate [N]")
    com_noise_std_range_m: tuple[float, float] = bounded((0.0, 0.003), ge=0, doc="noise on the COM position estimate [m]")
    com_velocity_noise_std_range_m_s: tuple[float, float] = bounded((0.0, 0.02), ge=0, doc="noise on the COM velocity estimate [m/s]")
    force_drift_range_n_s: tuple[float, float] = bounded((0.0, 0.0), doc="rate of the force estimate's drift (off by default) [N/s]")
    impact_spike_range_n: tuple[float, float] = bounded((0.0, 0.0), ge=0, doc="height of the impact pulse on the force estimate (off by default) [N]")
    impact_time_constant_range_s: tuple[float, float] = bounded((0.02, 0.02), gt=0, doc="decay time constant of the impact pulse [s]")


RANGE_FIELDS = {
    "robot_mass_scale": "robot_mass_scale_range",
    "floor_friction": "floor_friction_range",
    "servo_strength": "servo_strength_range",
    "control_delay_s": "control_delay_range_s",
    "force_noise_std_n": "force_noise_std_range_n",
    "force_bias_n": "force_bias_range_n",
    "com_noise_std_m": "com_noise_std_range_m",
    "com_velocity_noise_std_m_s": "com_velocity_noise_std_range_m_s",
    "force_drift_n_s": "force_drift_range_n_s",
    "impact_spike_n": "impact_spike_range_n",
    "impact_time_constant_s": "impact_time_constant_range_s",
}
"""Each :class:`Perturbation` field -> its :class:`RandomizationRanges` field."""

DRAWN_ONLY_WHERE_WIDE = frozenset({"force_drift_n_s", "impact_spike_n", "impact_time_constant_s"})
"""The fields :func:`draw` takes from the generator only where their range has a width (else its
value, with no number drawn): added after v1 and v2 were frozen, at their "off" ranges they leave
every later draw of a seed (the sensing's noise, the reset noise) where it was."""


def draw(rng: np.random.Generator, ranges: RandomizationRanges, period_s: float) -> Perturbation:
    """One :class:`Perturbation` from ``ranges``: each field uniformly, in field order (the delay
    uniformly among the whole control periods of ``period_s`` in its range; those of
    :data:`DRAWN_ONLY_WHERE_WIDE` with no draw where their range is one value)."""
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    values = {}
    for key in PERTURBATION_KEYS:
        low, high = getattr(ranges, RANGE_FIELDS[key])
        if low == high and key in DRAWN_ONLY_WHERE_WIDE:
            values[key] = float(low)
        elif key == "control_delay_s":
            first, last = math.ceil(low / period_s - 1e-9), math.floor(high / period_s + 1e-9)
            if last < first:
                raise ValueError(f"control_delay_range_s {(low, high)!r} holds no whole control period of {period_s:g} s")
            values[key] = int(rng.integers(first, last + 1)) * period_s
        else:
            values[key] = float(rng.uniform(low, high))
    return Perturbation(**values)


def pin(perturbation: Perturbation, options: Mapping[str, Any]) -> Perturbation:
    """``perturbation`` with the :data:`PERTURBATION_KEYS` given in ``options`` pinned (others ignored)."""
    pinned = {}
    for key in PERTURBATION_KEYS:
        if key in options:
            value = options[key]
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"reset option {key} must be a number, got {value!r}")
            pinned[key] = float(value)
    return dataclasses.replace(perturbation, **pinned) if pinned else perturbation


@dataclasses.dataclass(frozen=True)
class NominalModel:
    """The model values :func:`apply_physics` scales, as the model was built (so scaling never compounds)."""

    body_mass: np.ndarray
    body_inertia: np.ndarray
    robot_bodies: np.ndarray
    friction_geoms: np.ndarray
    geom_friction: np.ndarray
    leg_actuators: np.ndarray
    gainprm: np.ndarray
    biasprm: np.ndarray
    forcerange: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel, biped: Biped) -> NominalModel:
        robot = np.array(sorted({int(model.geom_bodyid[g]) for g in biped.robot_geoms}), dtype=int)
        geoms = np.array([model.geom(FLOOR_GEOM).id, *(model.geom(sole_geom(side)).id for side in SIDES)], dtype=int)
        legs = np.array([model.actuator(name).id for name in LEG_ACTUATORS], dtype=int)
        return cls(
            body_mass=model.body_mass[robot].copy(), body_inertia=model.body_inertia[robot].copy(), robot_bodies=robot,
            friction_geoms=geoms, geom_friction=model.geom_friction[geoms, 0].copy(), leg_actuators=legs,
            gainprm=model.actuator_gainprm[legs].copy(), biasprm=model.actuator_biasprm[legs].copy(),
            forcerange=model.actuator_forcerange[legs].copy(),
        )


def apply_physics(model: mujoco.MjModel, nominal: NominalModel, perturbation: Perturbation) -> None:
    """Set the robot's link masses and inertias, the soles' and floor's friction and the leg servos'
    strength from ``nominal`` and ``perturbation`` (then refresh the model's constants).

    MuJoCo takes the larger friction of two touching geoms, so the floor and both soles get the
    value. The servos' gain, damping and torque limit scale together, so their damping-to-gain
    ratio, which the controller's velocity feed-forward reads, stays nominal.
    """
    s = perturbation.robot_mass_scale
    model.body_mass[nominal.robot_bodies] = nominal.body_mass * s
    model.body_inertia[nominal.robot_bodies] = nominal.body_inertia * s
    model.geom_friction[nominal.friction_geoms, 0] = perturbation.floor_friction
    strength = perturbation.servo_strength
    model.actuator_gainprm[nominal.leg_actuators] = nominal.gainprm * strength
    model.actuator_biasprm[nominal.leg_actuators] = nominal.biasprm * strength
    model.actuator_forcerange[nominal.leg_actuators] = nominal.forcerange * strength
    mujoco.mj_setConst(model, mujoco.MjData(model))


class Sensing:
    """What the robot measures, from what the simulator has: the delayed, noisy, biased estimates.

    :meth:`sense` takes the exact :class:`~lipm_push_env.control.controller.RobotState` of an update and
    returns the one the controller gets: the COM position, velocity and push-force estimates of
    ``delay`` control periods ago (the current time kept, so the controller's clock runs on), each
    with its noise; the force estimate with its bias, its drift (``force_drift_n_s`` times the
    estimate's age since the first update sensed) and, from :meth:`touch` on, the impact pulse
    (``impact_spike_n`` decaying with ``impact_time_constant_s`` from the touch), each of the
    estimate's own time, so that the delay delays them too; the bias forces the arms' gravity
    compensation uses divided by the mass scale (the nominal model's, exactly, since every mass
    scales together). Noise is drawn from ``rng`` (the env's ``np_random``), one normal number
    per noisy quantity and update, in a fixed order (COM position, COM velocity, force).

    Where all three are noisy, the numbers of :data:`BLOCK_UPDATES` updates are drawn at once
    (the same numbers as one draw per update: numpy's normals come one after the other from the
    bit generator). :meth:`settle` then puts ``rng`` where one draw per update would have left it:
    call it before anything else draws from ``rng`` (the env does, whenever its ``np_random`` is
    read; :meth:`~lipm_push_env.sim.simulation.Simulation.perturb` does for the sensing it replaces).
    """

    BLOCK_UPDATES = 50
    """Updates whose noise one draw takes (a draw costs ~6 us inside the control loop, whatever its size)."""

    def __init__(self, perturbation: Perturbation, period_s: float, rng: np.random.Generator):
        self.perturbation = perturbation
        self._delay = perturbation.delay_periods(period_s)
        self._rng = rng
        self._past: collections.deque[RobotState] = collections.deque(maxlen=self._delay + 1)
        self._stds = (perturbation.com_noise_std_m, perturbation.com_velocity_noise_std_m_s, perturbation.force_noise_std_n)
        """The noise of the COM position, COM velocity and force estimates, in the order they are drawn."""
        self._all_noisy = min(self._stds) > 0
        self._block: list[float] = []
        """Standard normals drawn ahead (three per update); ``_used`` of them consumed."""
        self._used = 0
        self._block_start: dict | None = None
        """``rng``'s bit generator state before the block was drawn."""
        self._varies = perturbation.force_drift_n_s != 0 or perturbation.impact_spike_n != 0
        """The force estimate's error changes over the episode (drift or impact pulse)."""
        self._start_s = math.nan
        """The time of the first update sensed: the drift's origin."""
        self.touch_s = math.nan
        """The time of the update that first saw a hand touch the obstacle (nan before): the pulse's start."""

    @property
    def awaits_touch(self) -> bool:
        """An impact pulse is due at the hand's first touch, which has not come yet."""
        return self.perturbation.impact_spike_n > 0 and self.touch_s != self.touch_s

    def touch(self, time_s: float) -> None:
        """A hand touches the obstacle now (from the physics' contacts): the impact pulse starts
        at ``time_s``, if it has not started yet."""
        if self.touch_s != self.touch_s:
            self.touch_s = float(time_s)

    def episode_error_n(self, time_s: float) -> float:
        """The drift and the impact pulse on an estimate of ``time_s`` [N]."""
        p = self.perturbation
        error = p.force_drift_n_s * (time_s - self._start_s)
        since = time_s - self.touch_s
        if since >= 0:  # false while touch_s is nan
            error += p.impact_spike_n * math.exp(-since / p.impact_time_constant_s)
        return error

    def settle(self) -> None:
        """Give back the numbers drawn ahead and not used: ``rng`` is then exactly where one draw
        per update would have left it (its state before the block, advanced by the numbers used)."""
        if self._used < len(self._block):
            self._rng.bit_generator.state = self._block_start
            if self._used:
                self._rng.standard_normal(self._used)
        self._block, self._used, self._block_start = [], 0, None

    def _draw_block(self) -> list[float]:
        rng = self._rng
        self._block_start = rng.bit_generator.state
        self._block, self._used = rng.standard_normal(3 * self.BLOCK_UPDATES).tolist(), 0
        return self._block

    def sense(self, state: RobotState) -> RobotState:
        p = self.perturbation
        past = self._past
        past.append(state)
        old = past[0]  # the oldest kept: `delay` updates ago once the queue has filled
        std_x, std_v, std_f = self._stds
        if self._all_noisy:
            # The same numbers as three rng.normal(0, std) (= 0 + std z) in turn, from the block.
            block, i = self._block, self._used
            if i == len(block):
                block, i = self._draw_block(), 0
            self._used = i + 3
            noise_x, noise_v, noise_f = 0.0 + std_x * block[i], 0.0 + std_v * block[i + 1], 0.0 + std_f * block[i + 2]
        else:
            rng = self._rng
            noise_x, noise_v, noise_f = (rng.normal(0.0, std) if std > 0 else 0.0 for std in self._stds)
        com_x = old.com_x_m + noise_x
        com_vx = old.com_vx_m_s + noise_v
        force = old.push_force_est_n + p.force_bias_n + noise_f
        if self._varies:
            if self._start_s != self._start_s:
                self._start_s = state.time_s
            force += self.episode_error_n(old.time_s)
        scale = p.robot_mass_scale
        # qfrc_bias / scale in floats (numpy's division rounds each entry the same): no ufunc call.
        bias = np.array([q / scale for q in state.qfrc_bias.tolist()]) if scale != 1 else state.qfrc_bias
        return RobotState(state.time_s, state.qpos, state.qvel, bias, com_x, old.com_z_m, com_vx, force)
