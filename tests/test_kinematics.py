"""Inverse kinematics against forward kinematics: closed forms, eq. 5, and MuJoCo's own."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.core import lipm

from lipm_push_env.robot import names
from lipm_push_env.control.kinematics import (
    PostureSolver,
    arm_angles,
    contact_arm_angles,
    leg_angles,
    leg_ankle_position,
    two_link_ik,
)
from lipm_push_env.robot.model import Biped, build_model
from lipm_push_env.robot.names import SIDES
from lipm_push_env.core.params import ArmParams


@pytest.fixture(scope="module")
def robot():
    model = build_model()
    return model, Biped.from_model(model)


@pytest.mark.parametrize("bend", [1, -1])
def test_two_link_ik_reaches_random_targets(bend):
    rng = np.random.default_rng(3)
    l1, l2 = 0.3, 0.25
    for _ in range(200):
        r = rng.uniform(abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3)
        phi = rng.uniform(-math.pi, math.pi)
        x, z = r * math.cos(phi), r * math.sin(phi)
        a1, a2 = two_link_ik(x, z, l1, l2, bend)
        assert math.copysign(1.0, a2) == bend
        assert l1 * math.cos(a1) + l2 * math.cos(a1 + a2) == pytest.approx(x, abs=1e-12)
        assert l1 * math.sin(a1) + l2 * math.sin(a1 + a2) == pytest.approx(z, abs=1e-12)


def test_two_link_ik_rejects_unreachable_targets_and_bad_bend():
    with pytest.raises(ValueError, match="outside the reach"):
        two_link_ik(0.0, -0.61, 0.3, 0.3, -1)
    with pytest.raises(ValueError, match="outside the reach"):
        two_link_ik(0.01, 0.0, 0.3, 0.2, 1)
    with pytest.raises(ValueError, match="bend"):
        two_link_ik(0.0, -0.5, 0.3, 0.3, 0)


def _place(model, biped, data, pelvis, legs=None, arms=None):
    x, z, pitch = pelvis
    data.qpos[biped.root_qpos] = (x - biped.pelvis_offset_m[0], z - biped.pelvis_offset_m[1], pitch)
    if legs is not None:
        data.qpos[biped.leg_qpos] = legs
    if arms is not None:
        data.qpos[biped.arm_qpos] = arms
    mujoco.mj_kinematics(model, data)


def _random_pelvis_poses(seed: int, heights, max_pitch: float, n: int = 50):
    """(rng, (x, z, pitch)) pairs of random upright-ish pelvis poses."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng, (rng.uniform(-1, 1), rng.uniform(*heights), rng.uniform(-max_pitch, max_pitch))


def test_leg_ik_puts_mujoco_ankle_on_target_with_foot_flat(robot):
    model, biped = robot
    data = mujoco.MjData(model)
    for rng, pelvis in _random_pelvis_poses(4, (0.5, 0.62), 0.2):
        feet = [(pelvis[0] + rng.uniform(-0.15, 0.15), rng.uniform(0.055, 0.1)) for _ in SIDES]
        legs = sum((leg_angles(pelvis[0], pelvis[1], fx, fz, biped.thigh_m, biped.shin_m, pelvis[2]) for fx, fz in feet), ())
        _place(model, biped, data, pelvis, legs)
        for side, (fx, fz) in zip(SIDES, feet):
            ankle = data.xanchor[model.joint(names.leg_joint(side, "ankle")).id]
            assert ankle[[0, 2]] == pytest.approx([fx, fz], abs=1e-12)
            foot = data.xmat[model.body(names.body(side, "foot")).id].reshape(3, 3)
            np.testing.assert_allclose(foot, np.eye(3), atol=1e-12)
            knee = data.xanchor[model.joint(names.leg_joint(side, "knee")).id]
            hip = data.xanchor[model.joint(names.leg_joint(side, "hip")).id]
            # Knee forward: ahead of the hip-ankle line, measured perpendicular to it.
            line = ankle - hip
            assert line[2] * (knee - hip)[0] - line[0] * (knee - hip)[2] < 0


def test_leg_forward_kinematics_matches_mujoco(robot):
    model, biped = robot
    data = mujoco.MjData(model)
    for rng, pelvis in _random_pelvis_poses(5, (0.4, 0.7), 0.3):
        legs = rng.uniform(-1.0, 0.5, 6)
        _place(model, biped, data, pelvis, legs)
        for i, side in enumerate(SIDES):
            x, z = leg_ankle_position(pelvis[0], pelvis[1], legs[3 * i : 3 * i + 3], biped.thigh_m, biped.shin_m, pelvis[2])
            ankle = data.xanchor[model.joint(names.leg_joint(side, "ankle")).id]
            assert (x, z) == pytest.approx((ankle[0], ankle[2]), abs=1e-12)


def test_arm_ik_inverts_eq5_and_mujoco_hand(robot):
    model, biped = robot
    rng = np.random.default_rng(6)
    data = mujoco.MjData(model)
    for _ in range(50):
        tip = (rng.uniform(0.05, 0.3), rng.uniform(-0.35, 0.0))
        theta1, theta2 = arm_angles(*tip, biped.upper_arm_m, biped.lower_arm_m)
        assert theta2 < 0  # elbow down, in the paper's angles
        eq5 = lipm.arm_tip_position(theta1, theta2, biped.upper_arm_m, biped.lower_arm_m)
        assert eq5 == pytest.approx(tip, abs=1e-12)
        _place(model, biped, data, (0.0, 0.6, 0.0), arms=(theta1, theta2) * 2)
        for side in SIDES:
            shoulder = data.xanchor[model.joint(names.arm_joint(side, "shoulder")).id]
            hand = data.site_xpos[biped.hand_sites[side]]
            assert (hand - shoulder)[[0, 2]] == pytest.approx(tip, abs=1e-12)


def test_contact_posture_puts_the_hand_where_arm_params_say(robot):
    model, biped = robot
    arm = ArmParams(hand_ahead_of_front_m=0.12, hand_below_shoulder_m=0.25)
    theta = contact_arm_angles(biped, arm)
    data = mujoco.MjData(model)
    _place(model, biped, data, (0.3, 0.6, 0.0), arms=theta * 2)
    front = data.site_xpos[model.site(names.FRONT_SURFACE_SITE).id, 0]
    for side in SIDES:
        hand = biped.hand_geoms[side]
        shoulder = data.xanchor[model.joint(names.arm_joint(side, "shoulder")).id]
        assert data.geom_xpos[hand, 0] + model.geom_size[hand, 0] - front == pytest.approx(0.12, abs=1e-12)
        assert shoulder[2] - data.geom_xpos[hand, 2] == pytest.approx(0.25, abs=1e-12)


def _mujoco_com(model, biped, qpos):
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    return biped.com(data), data


def test_posture_solver_puts_the_whole_body_com_on_target(robot):
    model, biped = robot
    theta = contact_arm_angles(biped, ArmParams())
    solver = PostureSolver(model, biped, theta * 2, iterations=1)
    feet = ((0.03, 0.055), (-0.05, 0.07))
    target = (0.01, 0.655)
    qpos = solver.qpos(*target, feet, tolerance_m=1e-10)
    com, data = _mujoco_com(model, biped, qpos)
    assert com == pytest.approx(target, abs=1e-9)
    assert data.qpos[biped.root_qpos[2]] == 0.0  # upright
    for side, (fx, fz) in zip(SIDES, feet):
        ankle = data.xanchor[model.joint(names.leg_joint(side, "ankle")).id]
        assert ankle[[0, 2]] == pytest.approx([fx, fz], abs=1e-12)


def test_posture_solver_converges_from_its_last_solution(robot):
    model, biped = robot
    """Warm-started, each solve's error shrinks by the fraction of mass that stays with the feet."""
    theta = contact_arm_angles(biped, ArmParams())
    solver = PostureSolver(model, biped, theta * 2, iterations=1)
    feet = ((0.0, 0.055), (0.0, 0.055))
    errors = []
    for _ in range(4):
        pelvis_x, pelvis_z, legs = solver.solve(0.02, 0.655, feet)
        cx, cz = solver.com(pelvis_x, pelvis_z, legs)
        errors.append(math.hypot(cx - 0.02, cz - 0.655))
    assert errors[0] < 0.02
    # The feet (12% of the mass) stay put and the legs follow the pelvis only in part: each
    # iteration leaves about a fifth of the error (0.20 with the arms in the contact posture).
    for before, after in zip(errors, errors[1:]):
        assert after < 0.25 * before
    with pytest.raises(ValueError, match="iterations"):
        PostureSolver(model, biped, theta * 2, iterations=0)


def test_the_controllers_ankles_are_the_legs_forward_kinematics(robot):
    """BipedController.ankles_x is MuJoCo's ankle axes' x."""
    from lipm_push_env.sim.simulation import Simulation

    sim = Simulation(1)
    model, biped, data = sim.model, sim.biped, mujoco.MjData(sim.model)
    for rng, pelvis in _random_pelvis_poses(9, (0.4, 0.7), 0.3):
        legs = rng.uniform(-1.0, 0.5, 6)
        _place(model, biped, data, pelvis, legs)
        ankles = sim.controller.ankles_x(data.qpos)
        for i, side in enumerate(SIDES):
            assert ankles[i] == pytest.approx(data.xanchor[model.joint(names.leg_joint(side, "ankle")).id][0], abs=1e-12)
