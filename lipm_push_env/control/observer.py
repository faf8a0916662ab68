"""Reaction-force observer: the arm-tip force estimated from joint torques and motion.

The paper's experiment estimated the push force with a reaction force observer (its ref. 9):
joint torque minus the modelled dynamics, low-pass filtered. For the arm joints of a floating
base robot the equation of motion reads, row by row for the arm's degrees of freedom,

    (M(q) qdd)_arm + c(q, qd)_arm = tau_arm + tau_passive,arm + J_tip,arm^T f_env,

where ``M`` is the full joint-space inertia (its arm rows couple to the base and legs), ``c``
the Coriolis, centrifugal and gravity forces, ``tau_arm`` the actuator torques, ``J_tip,arm`` the
arm columns of the tip's translational Jacobian in the sagittal plane and ``f_env`` the force the
environment exerts on the tip. The observer differentiates the measured joint velocities for
``qdd`` over the interval since they were last sampled (:meth:`ReactionForceObserver.sample_velocity`,
or the previous update), solves the 2x2 system of the arm for ``f_env`` and passes the result
through a first-order low-pass filter that steps once per update.

The terms of the equation are those of the instant of the update, so ``qdd`` should be the
acceleration of that instant too: the simulation samples the velocities one physics timestep
before each update (as a joint servo loop running at the physics rate would), not a whole
control period before it. Walking freely at 50 Hz control, differentiating over the whole 20 ms
period reads up to 0.04 N of push that is not there (and ~0.5 N while the arms swing fast),
over the last 2 ms timestep 0.009 N; the contact threshold is 0.5 N.

The observer reports the push force, ``-f_env``: what the tip exerts on the obstacle (positive x
when pushing forward), the ``f_push`` of eqs. 7-9 and 20.

Only what a robot can know enters the estimate: its model (inertia, bias and passive forces),
its joint positions, velocities and torques. Contact forces are never read.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import mujoco
import numpy as np

# Rows of a MuJoCo translational Jacobian that span the sagittal plane (world x and z).
_SAGITTAL_ROWS = (0, 2)


class ReactionForceObserver:
    """Estimates the sagittal force one arm tip exerts on its environment.

    Args:
        model: the MuJoCo model.
        dof_ids: the two degrees of freedom of the arm (shoulder, elbow pitch).
        site_id: the site at the arm tip where the force acts.
        time_constant_s: time constant of the first-order low-pass filter [s].
    """

    STATE = ("_qvel_prev", "_time_prev", "_raw", "_force", "_alpha_dt", "dynamics_scale")
    """The attributes that change from update to update (and the perturbation's
    :attr:`dynamics_scale`): what :meth:`snapshot` saves. The others are the configuration, scratch
    arrays each update overwrites before reading, and the views of the last MjData updated from."""

    def __init__(self, model: mujoco.MjModel, dof_ids: Sequence[int], site_id: int, time_constant_s: float):
        dofs = np.asarray(dof_ids, dtype=int)
        if dofs.shape != (2,):
            raise ValueError(f"dof_ids must name exactly two arm degrees of freedom, got {list(dof_ids)!r}")
        if np.any(dofs < 0) or np.any(dofs >= model.nv):
            raise ValueError(f"dof_ids {list(dof_ids)!r} outside the model's {model.nv} degrees of freedom")
        if not 0 <= site_id < model.nsite:
            raise ValueError(f"site_id {site_id} outside the model's {model.nsite} sites")
        if not (math.isfinite(time_constant_s) and time_constant_s > 0):
            raise ValueError(f"time_constant_s must be > 0, got {time_constant_s!r}")
        self._model = model
        self._dof0, self._dof1 = int(dofs[0]), int(dofs[1])
        self._site = int(site_id)
        self.time_constant_s = float(time_constant_s)
        self._jacp = np.zeros((3, model.nv))
        self._qdd = np.zeros(model.nv)
        self._m_qdd = np.zeros(model.nv)
        self._qvel_prev = [0.0] * model.nv
        """The sampled joint velocities, as floats (the loop differentiates them entry by entry)."""
        self._time_prev = math.nan
        self._raw = (0.0, 0.0)
        self._force = (0.0, 0.0)
        self._alpha_dt = (math.nan, math.nan)
        """(dt, filter gain) of the last update: the gain's exponential is computed once per dt."""
        self._data: mujoco.MjData | None = None
        self._views: tuple[np.ndarray, ...] = ()
        """(qvel, qfrc_bias, qfrc_actuator, qfrc_passive) of ``_data``: an MjData attribute builds a
        new numpy view at each access, and one loop updates from the same data at every period."""
        self.dynamics_scale = 1.0
        """Factor from the simulated robot's ``M(q) qdd + c`` to the observer's model of it: 1 when
        the observer's model is the robot; ``1 / s`` when every link of the robot weighs ``s`` times
        its model (the observer keeps the nominal model)."""

    def snapshot(self) -> dict:
        """A copy of the estimate's state (:data:`STATE`): :meth:`restore` continues exactly from it."""
        return {name: copy.deepcopy(getattr(self, name)) for name in self.STATE}

    def restore(self, snapshot: dict) -> None:
        """Continue from a :meth:`snapshot` of this observer (the snapshot stays reusable)."""
        for name in self.STATE:
            setattr(self, name, copy.deepcopy(snapshot[name]))

    def _arrays(self, data: mujoco.MjData) -> tuple[np.ndarray, ...]:
        if data is not self._data:
            self._data = data
            self._views = (data.qvel, data.qfrc_bias, data.qfrc_actuator, data.qfrc_passive)
        return self._views

    def reset(self, data: mujoco.MjData) -> None:
        """Start a new estimate from the current state, with zero force."""
        self.sample_velocity(data)
        self._raw = (0.0, 0.0)
        self._force = (0.0, 0.0)

    def sample_velocity(self, data: mujoco.MjData) -> None:
        """Keep the joint velocities of now: the next :meth:`update` differentiates from them."""
        self._qvel_prev = self._arrays(data)[0].tolist()
        self._time_prev = data.time

    @property
    def force(self) -> np.ndarray:
        """The filtered push force (x, z) in the world frame [N]; a copy."""
        return np.array(self._force)

    @property
    def raw_force(self) -> np.ndarray:
        """The unfiltered estimate (x, z) of the last update [N]; a copy."""
        return np.array(self._raw)

    @property
    def push_x(self) -> float:
        """The filtered push force along world x [N] (the first entry of :attr:`force`)."""
        return self._force[0]

    @property
    def inertial_force(self) -> np.ndarray:
        """``M(q) qdd`` of the last update, for all degrees of freedom (a view: do not modify)."""
        return self._m_qdd

    def update(
        self, data: mujoco.MjData, dt: float, inertial_force: np.ndarray | None = None, resample: bool = True
    ) -> float:
        """Advance the estimate over one control period of ``dt`` seconds; read it from
        :attr:`force` (or :attr:`push_x`, which it returns).

        Call it once per control update, after the physics has advanced by ``dt``: ``data`` holds
        the inertia, bias and actuator forces MuJoCo computed during the last physics step. The
        accelerations are the change of the joint velocities since they were last sampled (by
        :meth:`sample_velocity`, :meth:`reset` or the previous update) over the time elapsed
        since; ``dt`` is the filter's step.
        Observers of one robot updated together may share ``M(q) qdd``: pass another one's
        :attr:`inertial_force` of this same update, and this one skips computing it, and sampling
        the velocities (it does not differentiate them).
        ``resample=False`` leaves the sampled velocities as they were, for a caller that samples
        them itself (:meth:`sample_velocity`) before the physics advances again.
        """
        if not 0.0 < dt < math.inf:
            raise ValueError(f"dt must be > 0 and finite, got {dt!r}")
        model, i, j = self._model, self._dof0, self._dof1
        qvel, bias, actuator, passive = self._arrays(data)
        if inertial_force is None:
            elapsed = data.time - self._time_prev
            if not elapsed > 0:
                raise ValueError(
                    f"no time has passed since the velocities were sampled (at {self._time_prev!r} s, now "
                    f"{float(data.time)!r} s): call reset() first, and update() after the physics has advanced"
                )
            # (qvel - qvel_prev) / elapsed in floats, entry by entry as numpy would round it: no ufunc
            # call in the control loop (the first one after a physics step costs ~5 us, its code evicted).
            self._qdd[:] = [(now - before) / elapsed for now, before in zip(qvel.tolist(), self._qvel_prev)]
            mujoco.mj_mulM(model, data, self._m_qdd, self._qdd)
            inertial_force = self._m_qdd
            if resample:
                self.sample_velocity(data)
        scale = self.dynamics_scale
        r0 = (inertial_force.item(i) + bias.item(i)) * scale - actuator.item(i) - passive.item(i)
        r1 = (inertial_force.item(j) + bias.item(j)) * scale - actuator.item(j) - passive.item(j)
        jac = self._jacp
        mujoco.mj_jacSite(model, data, jac, None, self._site)
        # J = [[a, b], [c, d]]: rows world x and z, columns the two arm joints. Solve J^T f = r.
        x, z = _SAGITTAL_ROWS
        a, b, c, d = jac.item(x, i), jac.item(x, j), jac.item(z, i), jac.item(z, j)
        det = a * d - b * c
        if abs(det) >= 1e-12:
            self._raw = (-((d * r0 - c * r1) / det), -((a * r1 - b * r0) / det))
        # else: a stretched or folded arm cannot sense a force along its singular direction:
        # the last raw estimate stays rather than dividing by zero.
        if self._alpha_dt[0] != dt:
            self._alpha_dt = (dt, 1.0 - math.exp(-dt / self.time_constant_s))
        alpha = self._alpha_dt[1]
        (raw_x, raw_z), (fx, fz) = self._raw, self._force
        self._force = force = (fx + alpha * (raw_x - fx), fz + alpha * (raw_z - fz))
        return force[0]


class ForceTare:
    """The force estimate's offset and noise, measured while the hand touches nothing: a running
    mean and variance of the estimate, and the count of consecutive updates the contact detector
    has seen above its threshold.

    A robot tares a force estimate that way before it touches anything: the offset of an estimate
    from joint torques (model errors, friction, sensor drift) is steady over seconds, its noise
    white at the control rate. Each sample reaches the mean and variance ``lag`` updates late, so
    the onset of a push (the force rising through the noise before the detector fires) is still
    held back when the contact is detected, and never taken; the samples the detector sees above
    its threshold are not offered at all. The first samples are averaged evenly, later ones
    exponentially (:meth:`add`).
    """

    __slots__ = ("lag", "samples", "mean_n", "variance_n2", "above", "_pending")

    def __init__(self, lag: int = 0) -> None:
        if isinstance(lag, bool) or not isinstance(lag, int) or lag < 0:
            raise ValueError(f"ForceTare.lag must be a whole number >= 0, got {lag!r}")
        self.lag = lag
        self.samples = 0
        self.mean_n = 0.0
        """The measured offset [N]."""
        self.variance_n2 = 0.0
        """The measured variance about it [N^2]."""
        self.above = 0
        """Consecutive updates above the contact threshold (their samples are not offered)."""
        self._pending: list[float] = []

    @property
    def std_n(self) -> float:
        """The measured noise, the running standard deviation [N]."""
        return math.sqrt(self.variance_n2)

    def offer(self, force_n: float, gain: float, gate_sigmas: float = math.inf) -> None:
        """Hold a sample back for ``lag`` updates, and :meth:`add` the one held longest."""
        pending = self._pending
        pending.append(force_n)
        if len(pending) > self.lag:
            self.add(pending.pop(0), gain, gate_sigmas)

    def add(self, force_n: float, gain: float, gate_sigmas: float = math.inf) -> None:
        """Take one sample into an exponentially weighted mean and variance with weight
        ``max(gain, 1 / samples)`` for the newest (so the first samples average evenly), unless it
        lies more than ``gate_sigmas`` measured standard deviations from the mean (a 3-sigma gate
        leaves the variance of white noise ~1.5% low)."""
        delta = force_n - self.mean_n
        if delta * delta > gate_sigmas * gate_sigmas * self.variance_n2:
            return
        self.samples += 1
        weight = 1.0 / self.samples
        weight = gain if gain > weight else weight
        self.mean_n += weight * delta
        self.variance_n2 = (1.0 - weight) * (self.variance_n2 + weight * delta * delta)

    def __deepcopy__(self, memo) -> ForceTare:
        other = ForceTare.__new__(ForceTare)
        for name in self.__slots__[:-1]:
            setattr(other, name, getattr(self, name))
        other._pending = list(self._pending)
        return other

    def __eq__(self, other) -> bool:
        return isinstance(other, ForceTare) and all(getattr(self, n) == getattr(other, n) for n in self.__slots__)
