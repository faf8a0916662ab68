"""The reaction-force observer against forces applied to a simulated arm."""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.control.observer import ReactionForceObserver

ARM_XML = """
<mujoco>
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <body name="base" pos="0 0 1">
      {base_joint}
      <geom type="box" size=".1 .1 .1" mass="6"/>
      <body name="upper">
        <joint name="shoulder" type="hinge" axis="0 1 0" damping="0.05"/>
        <geom type="capsule" fromto="0 0 0 .2 0 0" size=".02" mass=".7"/>
        <body name="lower" pos=".2 0 0">
          <joint name="elbow" type="hinge" axis="0 1 0" damping="0.05"/>
          <geom type="capsule" fromto="0 0 0 .23 0 0" size=".02" mass=".3"/>
          <site name="tip" pos=".23 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder"/>
    <motor joint="elbow"/>
  </actuator>
</mujoco>
"""

CONTROL_DT = 0.005
SUBSTEPS = 5


def _arm(floating: bool):
    base_joint = '<joint name="slide" type="slide" axis="1 0 0"/>' if floating else ""
    model = mujoco.MjModel.from_xml_string(ARM_XML.format(base_joint=base_joint))
    data = mujoco.MjData(model)
    dofs = [model.jnt_dofadr[model.joint(name).id] for name in ("shoulder", "elbow")]
    site = model.site("tip").id
    data.qpos[dofs] = (0.6, 0.9)
    mujoco.mj_forward(model, data)
    return model, data, dofs, site


def _run(model, data, dofs, site, observer, duration_s, f_env, base_force=lambda t: 0.0):
    """Hold the arm with PD plus bias compensation while ``f_env(t)`` pushes on its tip."""
    q_ref = data.qpos[dofs].copy()
    jacp = np.zeros((3, model.nv))
    history = []
    for _ in range(round(duration_s / CONTROL_DT)):
        qfrc_bias = data.qfrc_bias[dofs]
        data.ctrl[:] = 20.0 * (q_ref - data.qpos[dofs]) - 0.2 * data.qvel[dofs] + qfrc_bias
        for _ in range(SUBSTEPS):
            data.qfrc_applied[:] = 0.0
            force = np.array([f_env(data.time)[0], 0.0, f_env(data.time)[1]])
            mujoco.mj_jacSite(model, data, jacp, None, site)
            data.qfrc_applied[:] += jacp.T @ force
            if model.nv > 2:
                data.qfrc_applied[0] += base_force(data.time)
            mujoco.mj_step(model, data)
        observer.update(data, CONTROL_DT)
        history.append((data.time, observer.force))
    return history


@pytest.mark.parametrize("floating", [False, True], ids=["fixed_base", "accelerating_base"])
def test_constant_force_is_recovered(floating):
    model, data, dofs, site = _arm(floating)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.02)
    observer.reset(data)
    f_env = np.array([-12.0, 3.0])  # the obstacle pushes the tip back and up
    history = _run(
        model, data, dofs, site, observer, 1.5, lambda t: f_env,
        base_force=lambda t: 80.0 * math.sin(2 * math.pi * 1.5 * t),
    )
    late = np.array([f for t, f in history if t > 0.5])
    # The push force is the reaction of f_env, to within a few percent while the base shakes.
    np.testing.assert_allclose(late.mean(axis=0), -f_env, atol=0.1)
    assert np.max(np.abs(late + f_env)) < 0.6


def test_filter_time_constant():
    model, data, dofs, site = _arm(False)
    tau = 0.05
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=tau)
    observer.reset(data)
    t_on = 0.3
    history = _run(model, data, dofs, site, observer, t_on + 5 * tau,
                   lambda t: np.array([-10.0, 0.0]) if t >= t_on else np.zeros(2))
    times = np.array([t for t, _ in history])
    fx = np.array([f[0] for _, f in history])
    assert abs(fx[times < t_on - 0.05]).max() < 0.05
    at_tau = np.interp(t_on + tau, times, fx)
    # First-order lag: 1 - exp(-1) of the step after one time constant (to one control period).
    assert at_tau == pytest.approx(10.0 * (1 - math.exp(-1)), abs=10.0 * CONTROL_DT / tau)
    assert fx[-1] == pytest.approx(10.0 * (1 - math.exp(-5)), abs=0.15)


def test_zero_force_without_contact_while_moving():
    model, data, dofs, site = _arm(True)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.02)
    observer.reset(data)
    history = _run(model, data, dofs, site, observer, 1.0, lambda t: np.zeros(2),
                   base_force=lambda t: 80.0 * math.sin(2 * math.pi * 2 * t))
    assert max(np.abs(f).max() for t, f in history if t > 0.2) < 0.3


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"dof_ids": [0]}, "exactly two"),
        ({"dof_ids": [0, 99]}, "outside"),
        ({"site_id": 7}, "site_id"),
        ({"time_constant_s": 0.0}, "time_constant_s"),
        ({"time_constant_s": float("nan")}, "time_constant_s"),
    ],
)
def test_invalid_arguments(kwargs, message):
    model, data, dofs, site = _arm(False)
    args = {"dof_ids": dofs, "site_id": site, "time_constant_s": 0.02} | kwargs
    with pytest.raises(ValueError, match=message):
        ReactionForceObserver(model, **args)


def test_invalid_dt():
    model, data, dofs, site = _arm(False)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.02)
    observer.reset(data)
    with pytest.raises(ValueError, match="dt"):
        observer.update(data, 0.0)


def test_shared_inertial_force_gives_the_same_estimate():
    model, data, dofs, site = _arm(True)
    own, shared = (ReactionForceObserver(model, dofs, site, time_constant_s=0.02) for _ in range(2))
    own.reset(data)
    shared.reset(data)
    jacp = np.zeros((3, model.nv))
    for i in range(100):
        data.ctrl[:] = 0.3 * np.sin(0.1 * i)
        mujoco.mj_jacSite(model, data, jacp, None, site)
        data.qfrc_applied[:] = jacp.T @ np.array([-5.0, 0.0, 1.0])
        mujoco.mj_step(model, data, nstep=SUBSTEPS)
        own.update(data, CONTROL_DT)
        shared.update(data, CONTROL_DT, own.inertial_force)
        np.testing.assert_array_equal(own.force, shared.force)


def _driven(model, data, site, observer, steps, start=0):
    """Update ``observer`` over ``steps`` control periods of the arm driven by a varying torque and
    a force on its tip; the estimates."""
    jacp = np.zeros((3, model.nv))
    estimates = []
    for i in range(start, start + steps):
        data.ctrl[:] = 0.3 * np.sin(0.1 * i)
        mujoco.mj_jacSite(model, data, jacp, None, site)
        data.qfrc_applied[:] = jacp.T @ np.array([-5.0, 0.0, 1.0])
        mujoco.mj_step(model, data, nstep=SUBSTEPS)
        assert observer.update(data, CONTROL_DT) == observer.push_x == observer.force[0]
        estimates.append((observer.force.tolist(), observer.raw_force.tolist()))
    return estimates


def test_snapshot_restore_continues_identically():
    model, data, dofs, site = _arm(True)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.02)
    observer.reset(data)
    _driven(model, data, site, observer, 30)
    saved, saved_data = observer.snapshot(), copy.deepcopy(data)
    first = _driven(model, data, site, observer, 40, start=30)
    for _ in range(2):  # the snapshot stays reusable
        mujoco.mj_copyData(data, model, saved_data)
        observer.restore(saved)
        assert _driven(model, data, site, observer, 40, start=30) == first


def test_every_observer_attribute_is_either_snapshot_state_or_declared_not_to_be():
    """A new attribute must join STATE or this list, so it is snapshotted (or not) on purpose."""
    model, data, dofs, site = _arm(True)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.02)
    observer.reset(data)
    _driven(model, data, site, observer, 5)
    configuration = {"_model", "_dof0", "_dof1", "_site", "time_constant_s"}
    scratch = {"_jacp", "_qdd", "_m_qdd", "_data", "_views"}
    assert set(vars(observer)) == set(ReactionForceObserver.STATE) | configuration | scratch
    assert set(observer.snapshot()) == set(ReactionForceObserver.STATE)


def test_an_observer_switched_to_another_data_reads_that_data():
    """The observer keeps views of the MjData it last updated from: another one replaces them."""
    model, data, dofs, site = _arm(True)
    other = mujoco.MjData(model)
    other.qpos[:] = data.qpos
    other.qpos[dofs] = (0.2, 1.3)
    mujoco.mj_forward(model, other)
    switched, fresh = (ReactionForceObserver(model, dofs, site, time_constant_s=0.02) for _ in range(2))
    switched.reset(data)
    _driven(model, data, site, switched, 10)
    switched.reset(other)
    twin = copy.deepcopy(other)
    fresh.reset(twin)
    assert _driven(model, other, site, switched, 20) == _driven(model, twin, site, fresh, 20)


def test_the_differentiated_velocities_are_numpys_bit_for_bit():
    """update() differentiates the velocities in floats: M(q) times numpy's (qvel - qvel_prev) / elapsed exactly."""
    model, data, dofs, site = _arm(floating=True)
    observer = ReactionForceObserver(model, dofs, site, time_constant_s=0.01)
    data.qvel[:] = (0.3, -1.7, 2.9)
    observer.reset(data)
    before, t0 = data.qvel.copy(), data.time
    data.ctrl[:] = (0.4, -0.2)
    mujoco.mj_step(model, data, 3)
    observer.update(data, 3 * model.opt.timestep)
    expected = np.zeros(model.nv)
    mujoco.mj_mulM(model, data, expected, (data.qvel - before) / (data.time - t0))
    assert np.array_equal(observer.inertial_force, expected)
