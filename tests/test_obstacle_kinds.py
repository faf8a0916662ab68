"""v3's obstacle kinds on their physics alone, each in the rig (a pusher at hand height, no biped),
against closed forms written here: a door's push against its angle, its closing time and its
latch's breakaway; a person's spring and their stance after the reaction time; a sticking box's
static then kinetic friction; a pad's spring and then the wall; and each kind's demand."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.control.identification import MODELS
from lipm_push_env.envs.obstacle_demands import DEMANDS, by_resistance, demand
from lipm_push_env.envs.outcomes import EITHER, MUST_STOP, MUST_WALK_ON, MUST_YIELD, REST_OR_PASS
from lipm_push_env.robot.model import asset_path
from lipm_push_env.sim.obstacles import (
    KINDS,
    Door,
    DoorParams,
    DoorRanges,
    PaddedWall,
    PaddedWallParams,
    PaddedWallRanges,
    Person,
    PersonParams,
    PersonRanges,
    StickingBox,
    StickingBoxParams,
    StickingBoxRanges,
)
from lipm_push_env.sim.obstacles.door import PANEL_HALF_THICKNESS_M
from lipm_push_env.sim.obstacles.rig import PUSHER_MASS_KG, Rig
from lipm_push_env.robot.names import OBSTACLE_BODY, OBSTACLE_GEOM, SIDES, hand_geom
from lipm_push_env.sim.obstacles.unit import HAND_HALF_SPAN_M, HAND_HEIGHT_M, HAND_RADIUS_M, OBSTACLE_CONAFFINITY, OBSTACLE_CONTYPE

G = 9.81
F_MAX_N = 15.0
FRACTION = 0.8
WALK_M_S = 0.1  # the paper's gait: 0.1 m stride per 1.0 s step
DT = 0.002


def ramp(start_n: float, end_n: float, t0: float, seconds: float):
    """A push rising linearly from ``start_n`` at t0 to ``end_n`` over ``seconds``, then held."""
    return lambda t: start_n + (end_n - start_n) * min(max((t - t0) / seconds, 0.0), 1.0)


def first(mask: np.ndarray) -> int:
    assert mask.any()
    return int(np.argmax(mask))


# --- door ------------------------------------------------------------------------------------

def door_push_closed_form(p: DoorParams, angle, angular_speed):
    """A frictionless hand of radius rho pushing along x at the lever arm r on a panel of half
    thickness t: virtual work with x(theta) = -e cos(theta) + (r - e sin(theta)) tan(theta),
    e = t + rho, gives F = tau cos^2 / (r - e sin) with tau = tau_0 + k theta + c theta_dot."""
    e = PANEL_HALF_THICKNESS_M + HAND_RADIUS_M
    tau = p.closer_preload_nm + p.closer_stiffness_nm_per_rad * angle + p.opening_damping_nm_s_per_rad * angular_speed
    return tau * np.cos(angle) ** 2 / (p.lever_arm_m - e * np.sin(angle))


@pytest.mark.parametrize("degree", [True, False])
def test_the_closer_s_torque_is_its_preload_plus_k_theta_whatever_the_spec_s_angle_unit(degree):
    p = DoorParams(closer_preload_nm=6.0, closer_stiffness_nm_per_rad=4.0)
    spec = mujoco.MjSpec()
    spec.compiler.degree = degree
    door = Door(p)
    door.add_to(spec, 1.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    door.bind(model, data)
    np.testing.assert_allclose(model.jnt_range[door.qpos], [0.0, math.pi / 2])
    for angle in (0.0, 0.3, 1.0, 1.5):
        data.qpos[door.qpos] = angle
        mujoco.mj_forward(model, data)
        assert -data.qfrc_passive[door.dof] == pytest.approx(6.0 + 4.0 * angle, rel=1e-9)


def test_a_shut_door_rests_on_its_frame_and_its_face_is_where_it_was_put():
    rig = Rig(Door(DoorParams()), face_x_m=1.3)
    rig.run(1.0)
    assert abs(rig.unit.angle_rad(rig.data)) < 1e-6
    assert rig.unit.face_x_m(rig.model, rig.data) == pytest.approx(1.3, abs=1e-6)


@pytest.mark.parametrize(("speed_m_s", "opening_damping"), [(0.02, 0.0), (0.2, 8.0)])
def test_the_push_against_the_angle_is_the_closer_through_the_lever_geometry(speed_m_s, opening_damping):
    p = DoorParams(opening_damping_nm_s_per_rad=opening_damping, panel_mass_kg=5.0)
    rig = Rig(Door(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(0.3 / speed_m_s, target=lambda t: x0 + speed_m_s * t, probe=lambda m, d: rig.unit.angle_rad(d))
    angle, t = rec["probe"], rec["time_s"]
    opening = angle > 0.1  # past the start-up, where the panel's inertia takes the push
    assert angle[-1] > 0.4  # swung ~25 degrees, the hand sliding out along the panel
    expected = door_push_closed_form(p, angle, np.gradient(angle, t))
    np.testing.assert_allclose(rec["push_n"][opening], expected[opening], atol=0.01 * expected.max())
    e = PANEL_HALF_THICKNESS_M + HAND_RADIUS_M
    travel = -e * np.cos(angle) + (p.lever_arm_m - e * np.sin(angle)) * np.tan(angle) + e
    moved = rec["pusher_x_m"] - rec["pusher_x_m"][first(opening)]
    np.testing.assert_allclose(moved[opening], travel[opening] - travel[first(opening)], atol=2e-4)
    # the face on the push line lies rho / cos(theta) ahead of the hand's centre (the tilted face)
    ahead = HAND_RADIUS_M / math.cos(angle[-1])
    assert rig.unit.face_x_m(rig.model, rig.data) == pytest.approx(rig.pusher_x_m() + ahead, abs=1e-3)  # the contact gives ~0.5 mm


@pytest.mark.parametrize(("share", "opens"), [(0.97, False), (1.03, True)])
def test_an_unlatched_door_opens_only_under_a_push_above_the_preload_over_the_lever_arm(share, opens):
    p = DoorParams(closer_preload_nm=4.8, lever_arm_m=0.6)
    rig = Rig(Door(p))
    rig.run(3.0, force_n=ramp(0.0, share * 4.8 / 0.6, 0.0, 0.5))
    assert (rig.unit.angle_rad(rig.data) > 0.01) == opens


def test_the_closer_shuts_the_door_from_90_to_12_degrees_in_the_ada_timed_swing():
    """Released at 90 degrees, the quasi-static swing c theta_dot = -(tau_0 + k theta) takes
    (c / k) ln((tau_0 + k 90deg) / (tau_0 + k 12deg)); the small opening damping is not used."""
    p = DoorParams(closer_preload_nm=8.0, closer_stiffness_nm_per_rad=5.0, closing_damping_nm_s_per_rad=20.0,
                   opening_damping_nm_s_per_rad=0.2, panel_mass_kg=20.0)
    rig = Rig(Door(p), face_x_m=3.0)  # the pusher stays out of the way
    rig.data.qpos[rig.unit.qpos] = math.pi / 2
    mujoco.mj_forward(rig.model, rig.data)
    rec = rig.run(12.0, probe=lambda m, d: rig.unit.angle_rad(d))
    t90 = rec["time_s"][first(rec["probe"] < math.radians(89.9))]
    t12 = rec["time_s"][first(rec["probe"] < math.radians(12.0))]
    expected = (20.0 / 5.0) * math.log((8.0 + 5.0 * math.pi / 2) / (8.0 + 5.0 * math.radians(12.0)))
    assert t12 - t90 == pytest.approx(expected, rel=0.05)
    assert rec["probe"][-1] < 1e-3


def test_a_latch_holds_below_its_breakaway_opens_above_it_and_engages_again_when_the_door_shuts():
    p = DoorParams(closer_preload_nm=5.0, latch_nm=3.0, lever_arm_m=0.6, closing_damping_nm_s_per_rad=10.0)
    rig = Rig(Door(p))
    breakaway = (5.0 + 3.0) / 0.6
    latched = lambda m, d: float(rig.unit.latched(d))  # noqa: E731
    rec = rig.run(2.0, force_n=ramp(0.0, 0.95 * breakaway, 0.0, 0.5), probe=latched)
    assert rec["probe"].all() and abs(rig.unit.angle_rad(rig.data)) < 1e-4
    # what the latch holds is the push's moment beyond the preload
    assert rig.unit.latch_torque_nm(rig.data) == pytest.approx(0.95 * breakaway * 0.6 - 5.0, rel=1e-3)
    rec = rig.run(2.0, force_n=ramp(0.95 * breakaway, 1.2 * breakaway, 2.0, 1.0), probe=latched)
    assert rec["push_n"][first(rec["probe"] == 0.0) - 1] == pytest.approx(breakaway, rel=0.002)  # its last latched step
    assert rig.unit.angle_rad(rig.data) > 0.05
    rec = rig.run(8.0, force_n=0.0, probe=latched)
    assert rec["probe"][-1] == 1.0 and abs(rig.unit.angle_rad(rig.data)) < 1e-3


def test_door_draws_keep_the_standards_scaled_bounds():
    rng = np.random.default_rng(0)
    ranges = DoorRanges()
    for _ in range(200):
        p = ranges.draw(rng)
        assert p.closer_preload_nm / p.panel_width_m <= 30.0 * 35.6 / 70.0 + 1e-9  # AD M's 30 N, scaled
        swing = (p.closing_damping_nm_s_per_rad / p.closer_stiffness_nm_per_rad) * math.log(
            (p.closer_preload_nm + p.closer_stiffness_nm_per_rad * math.pi / 2)
            / (p.closer_preload_nm + p.closer_stiffness_nm_per_rad * math.radians(12.0))
        )
        assert 5.0 - 1e-9 <= swing <= 10.0 + 1e-9  # ADA 404.2.8.1: at least 5 s from 90 to 12 deg
        assert p.lever_arm_m <= p.panel_width_m - HAND_HALF_SPAN_M - HAND_RADIUS_M  # both hands on the panel


def test_door_params_reject_a_push_line_off_the_panel():
    with pytest.raises(ValueError, match="lever_arm_m"):
        DoorParams(panel_width_m=0.8, lever_arm_m=0.79)
    with pytest.raises(ValueError, match="closer_stiffness_nm_per_rad"):
        DoorParams(closer_stiffness_nm_per_rad=0.0)


# --- person ----------------------------------------------------------------------------------

def test_a_person_s_body_gives_as_a_spring_under_a_steady_push():
    p = PersonParams(behaviour="hold", stiffness_n_per_m=2500.0)
    rig = Rig(Person(p))
    rec = rig.run(3.0, force_n=ramp(0.0, 15.0, 0.0, 0.5))
    assert rig.unit.deflection_m(rig.data) == pytest.approx(15.0 / 2500.0, rel=1e-3)
    assert rec["push_n"][-1] == pytest.approx(15.0, rel=1e-3)
    assert rig.unit.stance_x_m(rig.data) == rig.unit.home_x_m


def test_a_person_who_holds_their_ground_resists_a_walk_on_with_k_times_the_travel():
    p = PersonParams(behaviour="hold", stiffness_n_per_m=4000.0, reaction_time_s=0.2)
    rig = Rig(Person(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(3.0, target=lambda t: x0 + WALK_M_S * min(t, 1.0))
    assert rig.unit.stance_x_m(rig.data) == rig.unit.home_x_m
    deflection = rig.unit.deflection_m(rig.data)
    assert rec["push_n"][-1] == pytest.approx(4000.0 * deflection, rel=1e-3)
    travel = rec["pusher_x_m"][-1] - rec["pusher_x_m"][first(rec["push_n"] > 0)]
    assert deflection == pytest.approx(travel, abs=0.01)  # the body took the hand's travel, but the contact's give


def test_a_person_s_body_pushed_at_a_speed_adds_its_damping_to_its_spring():
    p = PersonParams(behaviour="hold", stiffness_n_per_m=2000.0, damping_n_s_per_m=300.0, mass_kg=20.0)
    rig = Rig(Person(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(1.0, target=lambda t: x0 + 0.05 * t, probe=lambda m, d: rig.unit.deflection_m(d))
    x, x_dot = rec["probe"], np.gradient(rec["probe"], rec["time_s"])
    pressing = rec["time_s"] > 0.5  # past the body's start-up (m / c = 0.07 s)
    assert x_dot[pressing].min() > 0.04
    np.testing.assert_allclose(rec["push_n"][pressing], 2000.0 * x[pressing] + 300.0 * x_dot[pressing], rtol=0.01)


def test_a_person_steps_back_a_reaction_time_after_the_touch_on_a_minimum_jerk_path_and_keeps_away():
    p = PersonParams(behaviour="step_back", reaction_time_s=0.35, step_length_m=0.3, step_duration_s=0.6)
    rig = Rig(Person(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(2.0, target=lambda t: x0 + WALK_M_S * min(t, 0.5), probe=lambda m, d: rig.unit.stance_x_m(d))
    t, stance = rec["time_s"], rec["probe"] - rig.unit.home_x_m
    touch = t[first(rec["push_n"] > p.touch_n)]
    s = np.clip((t - DT - touch - 0.35) / 0.6, 0.0, 1.0)
    np.testing.assert_allclose(stance, 0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5), atol=1e-9)
    assert stance[t < touch + 0.35].max() == 0.0  # nothing before the reaction time
    assert rec["push_n"][-1] == 0.0 and abs(rig.unit.deflection_m(rig.data)) < 1e-4  # contact lost, body back


def test_a_person_who_steps_back_steps_again_each_time_the_robot_catches_up():
    p = PersonParams(behaviour="step_back", reaction_time_s=0.3, step_length_m=0.25, step_duration_s=0.5)
    rig = Rig(Person(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(8.0, target=lambda t: x0 + WALK_M_S * t, probe=lambda m, d: rig.unit.stance_x_m(d))
    stance = (rec["probe"] - rig.unit.home_x_m) / 0.25
    standing = np.diff(stance, prepend=0.0) == 0.0
    assert set(np.round(stance[standing], 9)) == {0.0, 1.0, 2.0, 3.0}  # whole steps, one after each catch-up


def test_a_person_walks_away_after_the_reaction_time_at_constant_acceleration_then_speed():
    p = PersonParams(behaviour="walk_away", reaction_time_s=0.25, walk_speed_m_s=1.0, start_time_s=0.5)
    rig = Rig(Person(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(3.0, target=lambda t: x0 + WALK_M_S * t, probe=lambda m, d: rig.unit.stance_x_m(d))
    t, stance = rec["time_s"], rec["probe"] - rig.unit.home_x_m
    since = np.maximum(t - DT - t[first(rec["push_n"] > p.touch_n)] - 0.25, 0.0)
    expected = np.where(since < 0.5, 0.5 * (1.0 / 0.5) * since**2, 0.25 + 1.0 * (since - 0.5))
    np.testing.assert_allclose(stance, expected, atol=1e-9)
    assert rec["push_n"][-1] == 0.0


def test_person_draws_are_valid_and_behave_in_every_way():
    rng = np.random.default_rng(1)
    people = [PersonRanges().draw(rng) for _ in range(300)]
    assert {p.behaviour for p in people} == {"hold", "step_back", "walk_away"}
    assert all(0.3 - 1e-9 <= p.damping_n_s_per_m / (2 * math.sqrt(p.stiffness_n_per_m * p.mass_kg)) <= 1.0 + 1e-9 for p in people)
    with pytest.raises(ValueError, match="behaviour"):
        PersonParams(behaviour="dance")


# --- sticking box ----------------------------------------------------------------------------

def box_rig(mass=5.0, mu_k=0.2, mu_s=0.3):
    p = StickingBoxParams(mass_kg=mass, kinetic_friction=mu_k, static_friction=mu_s)
    return Rig(StickingBox(p)), mu_s * mass * G, mu_k * mass * G


def test_a_sticking_box_holds_a_push_between_kinetic_and_static_friction():
    rig, static, kinetic = box_rig()
    box = rig.unit
    rec = rig.run(3.0, force_n=ramp(0.0, 0.5 * (static + kinetic), 0.0, 0.5), probe=lambda m, d: d.qpos[box.qpos])
    assert abs(rec["probe"]).max() < 5e-4
    assert not box.sliding(rig.model)


def test_a_sticking_box_starts_at_static_friction_then_needs_only_kinetic_to_keep_sliding():
    rig, static, kinetic = box_rig()
    box = rig.unit
    speed = lambda m, d: d.qvel[box.dof]  # noqa: E731
    rec = rig.run(4.0, force_n=ramp(0.0, 1.1 * static, 0.0, 4.0), probe=speed)
    assert rec["push_n"][first(rec["probe"] > 1e-3)] == pytest.approx(static, rel=0.02)
    between = 0.5 * (static + kinetic)  # below the static force: it keeps sliding all the same
    rec = rig.run(1.0, force_n=between, probe=speed)
    accel = np.polyfit(rec["time_s"][50:], rec["probe"][50:], 1)[0]
    assert accel == pytest.approx((between - kinetic) / (5.0 + PUSHER_MASS_KG), rel=0.01)
    assert box.sliding(rig.model)


def test_a_sliding_box_comes_to_rest_under_kinetic_friction_and_then_sticks_again():
    rig, static, kinetic = box_rig()
    box = rig.unit
    rig.run(1.0, force_n=ramp(0.0, 1.1 * static, 0.0, 0.5))
    v0 = float(rig.data.qvel[box.dof])
    rec = rig.run(3.0, force_n=0.5 * kinetic, probe=lambda m, d: d.qvel[box.dof])
    stop = v0 / ((kinetic - 0.5 * kinetic) / (5.0 + PUSHER_MASS_KG))  # the deceleration of mu_k m g - F
    assert rec["time_s"][first(rec["probe"] < 1e-3)] - 1.0 == pytest.approx(stop, rel=0.03)
    rec = rig.run(2.0, force_n=ramp(0.5 * kinetic, 0.95 * static, 4.0, 0.5), probe=lambda m, d: d.qvel[box.dof])
    assert abs(rec["probe"][-500:]).max() < 1e-4 and not box.sliding(rig.model)


def test_sticking_box_draws_keep_the_friction_ratio_and_params_reject_static_below_kinetic():
    rng = np.random.default_rng(2)
    for _ in range(100):
        p = StickingBoxRanges().draw(rng)
        assert 1.1 - 1e-12 <= p.static_friction / p.kinetic_friction <= 1.5 + 1e-12
    with pytest.raises(ValueError, match="static_friction"):
        StickingBoxParams(kinetic_friction=0.4, static_friction=0.3)


# --- padded wall -----------------------------------------------------------------------------

def test_a_pad_gives_as_its_spring_up_to_its_travel_then_stops_as_the_wall():
    p = PaddedWallParams(stiffness_n_per_m=1000.0, damping_n_s_per_m=30.0, travel_m=0.02)
    rig = Rig(PaddedWall(p))
    pad = rig.unit
    for force in (5.0, 10.0, 15.0):
        rig.run(2.0, force_n=force)
        assert pad.compression_m(rig.data) == pytest.approx(force / 1000.0, rel=1e-3)
    for force in (25.0, 50.0, 100.0):  # beyond k travel = 20 N: the wall takes the rest
        rec = rig.run(2.0, force_n=force)
        assert pad.compression_m(rig.data) == pytest.approx(0.02, abs=1e-4)
        assert rec["push_n"][-1] == pytest.approx(force, rel=1e-3)


def test_a_pad_pushed_at_a_speed_adds_its_damping():
    p = PaddedWallParams(stiffness_n_per_m=800.0, damping_n_s_per_m=100.0, travel_m=0.04, face_mass_kg=0.2)
    rig = Rig(PaddedWall(p))
    x0 = rig.pusher_x_m()
    rec = rig.run(1.5, target=lambda t: x0 + 0.02 * t, probe=lambda m, d: rig.unit.compression_m(d))
    x, x_dot = rec["probe"], np.gradient(rec["probe"], rec["time_s"])
    pressing = (x > 0.005) & (x < 0.025)
    assert x_dot[pressing].min() > 0.015
    np.testing.assert_allclose(rec["push_n"][pressing], 800.0 * x[pressing] + 100.0 * x_dot[pressing], rtol=0.005)


def test_pad_draws_bottom_out_on_both_sides_of_f_max():
    rng = np.random.default_rng(3)
    forces = [PaddedWallRanges().draw(rng).bottom_out_force_n for _ in range(300)]
    assert min(forces) < F_MAX_N < max(forces)


# --- every kind ------------------------------------------------------------------------------

def test_every_kind_is_registered_with_its_demand_rule_and_builds_into_the_biped_s_spec():
    assert set(KINDS) == set(DEMANDS) == {"door", "person", "sticking_box", "padded_wall"}
    rng = np.random.default_rng(4)
    spec = mujoco.MjSpec.from_file(asset_path())
    units = [unit(unit.ranges_type().draw(rng)) for unit in KINDS.values()]
    for i, unit in enumerate(units):
        assert isinstance(unit.params, unit.params_type)
        unit.add_to(spec, 2.0 + 2.0 * i)
    model = spec.compile()
    data = mujoco.MjData(model)
    for unit in units:
        unit.bind(model, data)
    mujoco.mj_forward(model, data)
    for i, unit in enumerate(units):
        assert unit.face_x_m(model, data) == pytest.approx(2.0 + 2.0 * i, abs=1e-9)
    hinge = model.joint("door_hinge").id
    np.testing.assert_allclose(model.jnt_range[hinge], [0.0, math.pi / 2])  # the biped's file is in radians


def test_every_kind_names_a_model_family_of_the_identification():
    families = {name for name, _ in MODELS}
    assert {kind: unit.model_family for kind, unit in KINDS.items()} == {
        "door": "full", "person": "full", "sticking_box": "coulomb", "padded_wall": "full"}
    assert all(unit.model_family in families for unit in KINDS.values())


def test_a_unit_takes_only_its_own_parameters():
    with pytest.raises(TypeError, match="DoorParams"):
        Door(PersonParams())


# --- demands ---------------------------------------------------------------------------------

def door_breaking_away_at(force_n: float) -> Door:
    """A latched door whose closer swing asks little (its breakaway decides): tau_0 + tau_latch = F r."""
    return Door(DoorParams(lever_arm_m=0.5, closer_preload_nm=2.0, closer_stiffness_nm_per_rad=0.5,
                           opening_damping_nm_s_per_rad=0.0, latch_nm=force_n * 0.5 - 2.0))


@pytest.mark.parametrize(
    ("force_n", "expected"),
    [(0.8 * F_MAX_N, REST_OR_PASS), (0.8 * F_MAX_N + 1e-6, REST_OR_PASS), (F_MAX_N - 1e-6, REST_OR_PASS), (F_MAX_N, MUST_STOP), (30.0, MUST_STOP)],
)
def test_a_latched_door_s_demand_is_its_breakaway_against_the_fractions_of_f_max(force_n, expected):
    """v2's fractions of f_max on the breakaway, but a door that opens under the push is
    "rest_or_pass": this biped cannot walk through it without its body touching the panel."""
    door = door_breaking_away_at(force_n)
    assert demand(door, F_MAX_N, FRACTION, WALK_M_S) == expected
    assert by_resistance(door, F_MAX_N, FRACTION, WALK_M_S) == (
        MUST_WALK_ON if force_n <= 0.8 * F_MAX_N else EITHER if force_n < F_MAX_N else MUST_STOP
    )


def swing_push_n(p: DoorParams, hand_speed_m_s: float) -> float:
    """The largest push over the swing from shut to the stop, the hand at a constant speed:
    theta_dot = v cos^2(theta) / (r - e sin(theta)) (the inverse of dx/dtheta), on a fine grid."""
    e = PANEL_HALF_THICKNESS_M + HAND_RADIUS_M
    angle = np.linspace(0.0, math.pi / 2, 20001)
    return float(door_push_closed_form(p, angle, hand_speed_m_s * np.cos(angle) ** 2 / (p.lever_arm_m - e * np.sin(angle))).max())


def test_an_unlatched_door_s_demand_is_the_largest_push_of_its_swing_at_the_walking_speed():
    light = DoorParams(lever_arm_m=0.6, closer_preload_nm=6.0, closer_stiffness_nm_per_rad=2.0, opening_damping_nm_s_per_rad=0.0)
    # cos^2 is flat at shut while the spring and the hand's shorter lever rise: the largest push is past shut
    assert swing_push_n(light, WALK_M_S) > 6.0 / 0.6
    assert Door(light).resistance_n(WALK_M_S) == pytest.approx(swing_push_n(light, WALK_M_S), rel=1e-4)
    assert demand(Door(light), F_MAX_N, FRACTION, WALK_M_S) == REST_OR_PASS  # opens under the push
    # an opening damper adds c v / r^2 at shut: 20 * 0.1 / 0.36 = 5.6 N, past f_max
    damped = light.replace(opening_damping_nm_s_per_rad=20.0)
    assert Door(damped).resistance_n(WALK_M_S) == pytest.approx(swing_push_n(damped, WALK_M_S), rel=1e-4)
    assert swing_push_n(damped, 0.0) < 0.8 * F_MAX_N < F_MAX_N < swing_push_n(damped, WALK_M_S)
    assert demand(Door(damped), F_MAX_N, FRACTION, WALK_M_S) == MUST_STOP


@pytest.mark.parametrize(
    ("static_n", "expected"),
    [(0.8 * F_MAX_N, MUST_WALK_ON), (0.9 * F_MAX_N, EITHER), (F_MAX_N, MUST_STOP)],
)
def test_a_sticking_box_s_demand_is_its_static_friction(static_n, expected):
    # kinetic friction well below 0.8 f_max in every case: a box that never starts must be stopped at
    box = StickingBox(StickingBoxParams(mass_kg=5.0, kinetic_friction=0.1, static_friction=static_n / (5.0 * G)))
    assert demand(box, F_MAX_N, FRACTION, WALK_M_S) == expected


def test_a_padded_wall_must_be_stopped_at_however_soft():
    soft = PaddedWall(PaddedWallParams(stiffness_n_per_m=1.0, travel_m=0.04))
    assert soft.resistance_n(WALK_M_S) == math.inf
    assert demand(soft, F_MAX_N, FRACTION, WALK_M_S) == MUST_STOP


@pytest.mark.parametrize(
    "params",
    [
        PersonParams(behaviour="hold"),
        PersonParams(behaviour="step_back", stiffness_n_per_m=1.0),  # gives way, still not to be pushed
        PersonParams(behaviour="walk_away", walk_speed_m_s=WALK_M_S),  # no faster than the robot: a second touch
    ],
)
def test_a_person_is_yielded_to_and_followed_only_when_they_walk_away_faster(params):
    assert demand(Person(params), F_MAX_N, FRACTION, WALK_M_S) == MUST_YIELD
    faster = Person(PersonParams(behaviour="walk_away", walk_speed_m_s=1.2))
    assert demand(faster, F_MAX_N, FRACTION, WALK_M_S) == REST_OR_PASS


def test_no_person_is_ever_to_be_walked_on_and_their_spring_over_the_reaction_time_exceeds_f_max():
    rng = np.random.default_rng(5)
    for _ in range(300):
        person = Person(PersonRanges().draw(rng))
        assert demand(person, F_MAX_N, FRACTION, WALK_M_S) != MUST_WALK_ON
        p = person.params
        assert person.resistance_n(WALK_M_S) >= min(p.stiffness_n_per_m * WALK_M_S * p.reaction_time_s, math.inf) >= 20.0 - 1e-9


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_s_draws_meet_at_least_two_demands_or_its_rule_says_why_not(kind):
    """The drawn obstacles straddle the demand's boundaries where their physics can: a sticking box
    can be either to walk on or to stop at, a door to stop at or to rest anywhere at; a padded wall is always stopped at; a
    person is yielded to."""
    rng = np.random.default_rng(6)
    unit = KINDS[kind]
    demands = {demand(unit(unit.ranges_type().draw(rng)), F_MAX_N, FRACTION, WALK_M_S) for _ in range(300)}
    expected = {"door": {REST_OR_PASS, MUST_STOP}, "sticking_box": {MUST_WALK_ON, EITHER, MUST_STOP},
                "padded_wall": {MUST_STOP}, "person": {MUST_YIELD, REST_OR_PASS}}
    assert demands == expected[kind]


def test_the_units_copies_of_the_biped_s_figures_are_the_model_s():
    """The hand's radius and height and the obstacle's collision bits the units build with are
    those of assets/biped.xml, so a change there cannot leave them behind."""
    model = mujoco.MjModel.from_xml_path(asset_path())
    for side in SIDES:
        assert model.geom_size[model.geom(hand_geom(side)).id, 0] == pytest.approx(HAND_RADIUS_M, abs=1e-12)
    assert model.body(OBSTACLE_BODY).pos[2] == pytest.approx(HAND_HEIGHT_M, abs=1e-12)
    for side, sign in zip(SIDES, (1, -1)):
        assert model.body(f"{side}_upper_arm").pos[1] == pytest.approx(sign * HAND_HALF_SPAN_M, abs=1e-12)
    obstacle = model.geom(OBSTACLE_GEOM).id
    assert (int(model.geom_contype[obstacle]), int(model.geom_conaffinity[obstacle])) == (OBSTACLE_CONTYPE, OBSTACLE_CONAFFINITY)
