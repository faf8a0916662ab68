"""The ZMP oracle (tests/zmp_oracle.py) against hand computations and boxes resting on a MuJoCo
floor, and the product's ZMP (the simulation's, from the feet's contact sensors) against the
oracle over a walk and a stop at a wall, control period by control period."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.experiments import reproduce
from lipm_push_env.core.params import ObstacleParams
from lipm_push_env.sim.simulation import Simulation
from zmp_oracle import foot_geom_ids, read_zmp, support_interval, zmp_margin, zmp_x_from_contacts

G = 9.81
SOLE = 0.27


def _moment_y_about(point_x, points, forces):
    """y moment of the forces about (point_x, 0, 0), by cross products."""
    arms = np.asarray(points) - np.array([point_x, 0.0, 0.0])
    return float(np.sum(np.cross(arms, np.asarray(forces))[:, 1]))


def test_zmp_of_two_vertical_forces_is_their_weighted_mean():
    assert zmp_x_from_contacts([0.0, 0.2], [0.0, 0.0], [[0, 0, 10.0], [0, 0, 30.0]]) == pytest.approx(0.15)


def test_zmp_has_no_moment_with_tangential_forces_at_penetrating_points():
    rng = np.random.default_rng(3)
    x = rng.uniform(-0.2, 0.2, 6)
    z = rng.uniform(-2e-3, 0.0, 6)
    forces = np.column_stack([rng.uniform(-5, 5, 6), rng.uniform(-5, 5, 6), rng.uniform(1, 40, 6)])
    p = zmp_x_from_contacts(x, z, forces)
    points = np.column_stack([x, np.zeros(6), z])
    assert _moment_y_about(p, points, forces) == pytest.approx(0.0, abs=1e-12)
    assert abs(_moment_y_about(p + 0.01, points, forces)) > 0.01


def test_support_interval_spans_the_soles_in_contact():
    assert support_interval([0.3], SOLE) == pytest.approx((0.165, 0.435))
    assert support_interval([0.4, 0.1], SOLE) == pytest.approx((0.1 - 0.135, 0.4 + 0.135))


@pytest.mark.parametrize(
    ("zmp", "expected"), [(0.0, 0.135), (0.1, 0.035), (-0.13, 0.005), (0.135, 0.0), (0.2, -0.065), (-0.3, -0.165)]
)
def test_margin_is_the_signed_distance_to_the_nearest_edge(zmp, expected):
    assert zmp_margin(zmp, (-0.135, 0.135)) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: zmp_x_from_contacts([], [], np.zeros((0, 3))), "non-empty"),
        (lambda: zmp_x_from_contacts([0.0], [0.0, 0.0], [[0, 0, 1.0]]), "shape"),
        (lambda: zmp_x_from_contacts([0.0], [0.0], [[0, 0, 1.0, 0.0]]), "shape"),
        (lambda: zmp_x_from_contacts([math.nan], [0.0], [[0, 0, 1.0]]), "finite"),
        (lambda: zmp_x_from_contacts([0.0, 0.1], [0.0, 0.0], [[0, 0, 1.0], [0, 0, -1.0]]), "normal force"),
        (lambda: support_interval([], SOLE), "no sole"),
        (lambda: support_interval([0.0, math.inf], SOLE), "finite"),
        (lambda: support_interval([0.0], 0.0), "sole_length_m"),
        (lambda: zmp_margin(math.nan, (0.0, 1.0)), "finite"),
        (lambda: zmp_margin(0.5, (1.0, 0.0)), "x_min <= x_max"),
    ],
)
def test_invalid_input_raises(call, words):
    with pytest.raises(ValueError, match=words):
        call()


# Two free boxes (soles) on a plane. "left" carries an extra point mass on a massless-looking
# post, offset along x, so its centre of mass is not at the sole's centre.
SCENE_XML = """
<mujoco>
  <option timestep="0.001" gravity="0 0 -{g}"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="left" pos="{x_left} 0 {z_left}">
      <freejoint/>
      <geom name="left_sole" type="box" size="{half} 0.07 0.02" mass="2.0"/>
      <geom name="load" type="sphere" size="0.01" pos="{load_dx} 0 0.1" mass="{load_kg}" contype="0" conaffinity="0"/>
    </body>
    <body name="right" pos="{x_right} 0 0.02">
      <freejoint/>
      <geom name="right_sole" type="box" size="{half} 0.07 0.02" mass="3.0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _scene(x_left=0.0, x_right=0.6, load_dx=0.05, load_kg=1.0, z_left=0.02):
    xml = SCENE_XML.format(
        g=G, half=SOLE / 2, x_left=x_left, x_right=x_right, load_dx=load_dx, load_kg=load_kg, z_left=z_left
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    feet = {"left": [model.geom("left_sole").id], "right": [model.geom("right_sole").id]}
    return model, data, feet


def _settle(model, data, seconds=1.0, torque_y=0.0):
    data.xfrc_applied[model.body("left").id, 4] = torque_y
    mujoco.mj_step(model, data, nstep=round(seconds / model.opt.timestep))
    mujoco.mj_forward(model, data)


def _com_x(model, data, body):
    return float(data.subtree_com[model.body(body).id, 0])


def test_a_resting_box_has_its_zmp_under_its_centre_of_mass():
    model, data, feet = _scene(x_left=0.1, load_dx=0.06, load_kg=1.5)
    _settle(model, data)
    reading = read_zmp(model, data, {"left": feet["left"]}, SOLE)
    com = _com_x(model, data, "left")
    assert com == pytest.approx(0.1 + 1.5 * 0.06 / 3.5, abs=1e-4)
    assert reading.zmp_x == pytest.approx(com, abs=1e-4)
    assert reading.normal_force["left"] == pytest.approx(3.5 * G, rel=1e-3)
    assert reading.in_contact == {"left": True}
    sole_x = float(data.geom_xpos[feet["left"][0], 0])
    assert reading.support == pytest.approx((sole_x - SOLE / 2, sole_x + SOLE / 2))
    assert reading.margin_m == pytest.approx(SOLE / 2 - (com - sole_x), abs=1e-4)


def test_an_external_torque_shifts_the_zmp_by_torque_over_weight():
    torque = 2.0
    model, data, feet = _scene(load_dx=0.0)
    _settle(model, data)
    still = read_zmp(model, data, {"left": feet["left"]}, SOLE).zmp_x
    _settle(model, data, torque_y=torque)
    pushed = read_zmp(model, data, {"left": feet["left"]}, SOLE).zmp_x
    weight = 3.0 * G
    assert torque / weight > 0.05
    assert pushed - still == pytest.approx(torque / weight, abs=2e-4)


def test_two_soles_share_the_weight_and_span_the_support():
    model, data, feet = _scene(x_left=0.0, x_right=0.6, load_dx=0.0, load_kg=1.0)
    _settle(model, data)
    reading = read_zmp(model, data, feet, SOLE)
    x_left, x_right = (float(data.geom_xpos[feet[name][0], 0]) for name in ("left", "right"))
    assert reading.zmp_x == pytest.approx((3.0 * x_left + 3.0 * x_right) / 6.0, abs=1e-4)
    assert reading.support == pytest.approx((x_left - SOLE / 2, x_right + SOLE / 2))
    assert reading.normal_force["right"] == pytest.approx(3.0 * G, rel=1e-3)
    assert reading.in_contact == {"left": True, "right": True}


def test_a_lifted_sole_is_out_of_contact_and_no_contact_gives_no_zmp():
    model, data, feet = _scene(z_left=1.5)
    _settle(model, data, seconds=0.3)
    one = read_zmp(model, data, feet, SOLE)
    assert one.in_contact == {"left": False, "right": True}
    assert one.zmp_x == pytest.approx(float(data.geom_xpos[feet["right"][0], 0]), abs=1e-3)
    none = read_zmp(model, data, {"left": feet["left"]}, SOLE)
    assert none.in_contact == {"left": False}
    assert math.isnan(none.zmp_x) and none.margin_m == -math.inf


def test_sole_centres_can_be_given_explicitly():
    model, data, feet = _scene(load_dx=0.0)
    _settle(model, data)
    reading = read_zmp(model, data, feet, SOLE, sole_centres_x={"left": 0.01, "right": 0.6})
    assert reading.support == pytest.approx((0.01 - SOLE / 2, 0.6 + SOLE / 2))


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"foot_geom_ids": {"left": []}}, "empty"),
        ({"foot_geom_ids": {"left": [99]}}, "outside"),
        ({"min_normal_force_n": -1.0}, "min_normal_force_n"),
        ({"sole_length_m": -0.1}, "sole_length_m"),
    ],
)
def test_read_zmp_rejects_bad_arguments(kwargs, words):
    model, data, feet = _scene()
    _settle(model, data, seconds=0.05)
    arguments = {"foot_geom_ids": feet, "sole_length_m": SOLE, **kwargs}
    with pytest.raises(ValueError, match=words):
        read_zmp(model, data, **arguments)


def test_the_force_on_the_foot_is_upward_whichever_geom_mujoco_lists_first():
    # A box floor in a body after the foot's has the higher geom id: the foot becomes geom1.
    xml = f"""
    <mujoco>
      <option gravity="0 0 -{G}"/>
      <worldbody>
        <body pos="0.05 0 0.02"><freejoint/><geom name="sole" type="box" size="{SOLE / 2} 0.07 0.02" mass="2"/></body>
        <body pos="0 0 -0.1"><geom name="floor" type="box" size="2 2 0.1"/></body>
      </worldbody>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=1000)
    mujoco.mj_forward(model, data)
    assert data.ncon > 0 and np.all(data.contact.geom1[: data.ncon] == model.geom("sole").id)
    reading = read_zmp(model, data, {"left": [model.geom("sole").id]}, SOLE)
    assert reading.normal_force["left"] == pytest.approx(2.0 * G, rel=1e-3)
    assert reading.zmp_x == pytest.approx(float(data.subtree_com[1, 0]), abs=1e-4)


# -- the product's ZMP against the oracle --------------------------------------------------------

SENSOR_ZMP_TOLERANCE_M = 3e-3
"""How far the simulation's ZMP may lie from the oracle's in any control period.

The two differ only where there is friction. MuJoCo's net-force reduction of a sole's contact
sensor puts the sole's force at its contacts' centroid weighted by each contact force's magnitude,
where the ZMP weights them by their vertical force, and the simulation leaves out the moment of
the tangential forces about the floor (their points lie inside the contacts' ~0.3 mm of
penetration). In LIPM walking the tangential force is a fraction ~|x - p| / z_b <~ 0.2 of the
normal one, which moves the weights by ~2 % and the ZMP by about a millimetre (1.7 mm at most
over these runs). 3 mm is 2 % of the sole's half-length and well inside the smallest margins the
project reports (45 mm and more), so a margin read from the sensors is right to that accuracy;
a sensor read from the wrong foot, frame or instant is off by centimetres.
"""


def _sensor_and_oracle(sim: Simulation, until_s: float) -> list[tuple]:
    """(measurement, oracle reading) at the end of every control period until ``until_s``."""
    feet = foot_geom_ids(sim.biped)
    rows = []
    while sim.data.time < until_s - 1e-9:
        measurement = sim.advance()
        rows.append((measurement, read_zmp(sim.model, sim.data, feet, sim.biped.sole_length_m)))
    return rows


def _assert_sensor_zmp_is_the_oracles(rows: list[tuple]) -> None:
    double = 0
    for m, oracle in rows:
        # The same soles are loaded: the support intervals are the same numbers.
        assert m.support_m == oracle.support or (math.isnan(m.support_m[0]) and math.isnan(oracle.support[0])), m.time_s
        assert m.zmp_x_m == pytest.approx(oracle.zmp_x, abs=SENSOR_ZMP_TOLERANCE_M), m.time_s
        assert m.zmp_margin_m == pytest.approx(oracle.margin_m, abs=SENSOR_ZMP_TOLERANCE_M), m.time_s
        double += all(oracle.in_contact.values())
    assert 0 < double < len(rows)  # both single and double support were compared


def test_the_simulations_zmp_is_the_oracles_over_a_walk():
    sim = Simulation(4)
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.reset_standing()
    rows = _sensor_and_oracle(sim, sim.plan.end_time_s + 0.5)
    assert not any(m.fell for m, _ in rows)
    _assert_sensor_zmp_is_the_oracles(rows)


def test_the_simulations_zmp_is_the_oracles_in_a_stop_at_a_wall():
    experiment = reproduce.Experiment()
    sim = Simulation(experiment.n_steps)
    sim.configure_obstacle(ObstacleParams(kind="wall", x_m=reproduce.wall_position(experiment)))
    sim.reset_standing()
    rows = _sensor_and_oracle(sim, 7.0)
    assert math.isfinite(sim.controller.contact_time_s) and rows[-1][0].push_force_true_n > 1.0  # it pushes the wall
    assert abs(rows[-1][0].com_vx_m_s) < 0.01 and not any(m.fell or m.collided for m, _ in rows)  # and has stopped
    _assert_sensor_zmp_is_the_oracles(rows)
