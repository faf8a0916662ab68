"""Domain randomisation: draws, pinning, the physics it changes and the sensing it perturbs."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from lipm_push_env.control.controller import RobotState
from lipm_push_env.robot.names import FLOOR_GEOM, LEG_ACTUATORS, sole_geom
from lipm_push_env.core.params import ObstacleParams
from lipm_push_env.sim.randomize import (
    NOMINAL,
    PERTURBATION_KEYS,
    RANGE_FIELDS,
    NominalModel,
    Perturbation,
    RandomizationRanges,
    Sensing,
    apply_physics,
    draw,
    pin,
)
from lipm_push_env.sim.simulation import Simulation

PERIOD_S = 0.02


def test_every_perturbation_has_its_range_and_the_nominal_one_senses_exactly():
    assert set(RANGE_FIELDS) == set(PERTURBATION_KEYS)
    assert set(RANGE_FIELDS.values()) == {f.name for f in dataclasses.fields(RandomizationRanges)}
    assert NOMINAL.senses_exactly
    assert not Perturbation(robot_mass_scale=1.1).senses_exactly  # the observer's model is then wrong


def test_draws_are_seeded_fill_their_ranges_and_the_delay_is_whole_periods():
    ranges = RandomizationRanges()
    first = [draw(np.random.default_rng(3), ranges, PERIOD_S) for _ in range(2)]
    assert first[0] == first[1]
    rng = np.random.default_rng(0)
    draws = [draw(rng, ranges, PERIOD_S) for _ in range(600)]
    for key, field in RANGE_FIELDS.items():
        low, high = getattr(ranges, field)
        values = np.array([getattr(p, key) for p in draws])
        assert low - 1e-12 <= values.min() and values.max() <= high + 1e-12, key
    delays = sorted({round(p.control_delay_s / PERIOD_S, 9) for p in draws})
    assert delays == [0.0, 1.0, 2.0]  # 0, 20 and 40 ms, each about a third of the time
    counts = [sum(round(p.control_delay_s / PERIOD_S) == k for p in draws) for k in range(3)]
    assert min(counts) > 150


def test_pinning_replaces_only_the_named_values_and_checks_them():
    drawn = draw(np.random.default_rng(1), RandomizationRanges(), PERIOD_S)
    pinned = pin(drawn, {"robot_mass_scale": 1.2, "obstacle_kind": "wall"})
    assert pinned.robot_mass_scale == 1.2 and pinned.floor_friction == drawn.floor_friction
    with pytest.raises(ValueError, match="robot_mass_scale must be > 0"):
        pin(drawn, {"robot_mass_scale": -1.0})
    with pytest.raises(ValueError, match="force_bias_n must be a number"):
        pin(drawn, {"force_bias_n": "large"})
    with pytest.raises(ValueError, match="control_delay_s must be a whole number of control periods"):
        Perturbation(control_delay_s=0.03).delay_periods(PERIOD_S)


@pytest.mark.parametrize(
    "field, value, message",
    [("floor_friction_range", (1.2, 0.5), "low <= high"), ("servo_strength_range", (0.0, 1.0), "must be > 0"),
     ("force_noise_std_range_n", 0.1, "a \\(low, high\\) tuple")],
)
def test_bad_ranges_raise_naming_the_field(field, value, message):
    with pytest.raises(ValueError, match=f"RandomizationRanges.{field}.*{message}"):
        RandomizationRanges(**{field: value})


def test_a_delay_range_without_a_whole_period_is_an_error():
    with pytest.raises(ValueError, match="holds no whole control period"):
        draw(np.random.default_rng(0), RandomizationRanges(control_delay_range_s=(0.005, 0.015)), PERIOD_S)


def _sim() -> Simulation:
    sim = Simulation(6)
    sim.reset_standing()
    return sim


def test_apply_physics_scales_from_the_nominal_model_and_never_compounds():
    sim = _sim()
    model, nominal = sim.model, NominalModel.of(sim.model, sim.biped)
    mass0 = float(model.body_subtreemass[sim.biped.root_body])
    floor, legs = model.geom(FLOOR_GEOM).id, [model.actuator(name).id for name in LEG_ACTUATORS]
    gain0, limit0 = model.actuator_gainprm[legs, 0].copy(), model.actuator_forcerange[legs].copy()
    p = Perturbation(robot_mass_scale=1.2, floor_friction=0.6, servo_strength=0.9)
    for _ in range(2):
        apply_physics(model, nominal, p)
    assert model.body_subtreemass[sim.biped.root_body] == pytest.approx(1.2 * mass0, rel=1e-12)
    assert model.geom_friction[floor, 0] == model.geom_friction[model.geom(sole_geom("left")).id, 0] == 0.6
    assert np.allclose(model.actuator_gainprm[legs, 0], 0.9 * gain0) and np.allclose(model.actuator_forcerange[legs], 0.9 * limit0)
    # The damping-to-gain ratio the controller's feed-forward reads stays the nominal one.
    ratio = model.actuator_biasprm[legs, 2] / model.actuator_gainprm[legs, 0]
    assert np.allclose(ratio, nominal.biasprm[:, 2] / nominal.gainprm[:, 0])
    apply_physics(model, nominal, NOMINAL)
    assert model.body_subtreemass[sim.biped.root_body] == pytest.approx(mass0, rel=1e-12)
    assert np.array_equal(model.actuator_gainprm[legs, 0], gain0)


def _state(t: float, x: float, v: float, f: float) -> RobotState:
    return RobotState(t, np.zeros(3), np.zeros(3), np.full(3, 2.0), x, 0.6, v, f)


def test_sensing_delays_the_estimates_by_whole_periods_and_keeps_the_clock():
    sensing = Sensing(Perturbation(control_delay_s=2 * PERIOD_S), PERIOD_S, np.random.default_rng(0))
    sensed = [sensing.sense(_state(0.02 * i, 0.01 * i, 0.1 * i, 1.0 * i)) for i in range(6)]
    assert [s.time_s for s in sensed] == [0.02 * i for i in range(6)]
    # Until the queue has filled, the oldest state kept; then the one two updates before.
    assert [s.com_x_m for s in sensed] == [0.0, 0.0, 0.0, 0.01, 0.02, 0.03]
    assert [s.push_force_est_n for s in sensed] == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]


def test_sensing_adds_the_bias_exactly_and_noise_of_the_given_spread():
    bias = Sensing(Perturbation(force_bias_n=0.3), PERIOD_S, np.random.default_rng(0))
    assert bias.sense(_state(0.0, 0.1, 0.2, 1.5)).push_force_est_n == 1.5 + 0.3
    p = Perturbation(force_noise_std_n=0.5, com_noise_std_m=0.002, com_velocity_noise_std_m_s=0.01)
    noisy = Sensing(p, PERIOD_S, np.random.default_rng(0))
    rows = np.array([(s.push_force_est_n, s.com_x_m, s.com_vx_m_s) for s in (noisy.sense(_state(0.0, 0.1, 0.2, 1.0)) for _ in range(4000))])
    assert rows.mean(axis=0) == pytest.approx([1.0, 0.1, 0.2], abs=0.03)
    assert rows.std(axis=0) == pytest.approx([0.5, 0.002, 0.01], rel=0.05)


@pytest.mark.parametrize("stds", [(0.002, 0.01, 0.5), (0.0, 0.01, 0.5), (0.002, 0.0, 0.0), (0.0, 0.0, 0.0)])
def test_sensing_draws_one_normal_per_noisy_estimate_in_order(stds):
    # The noise is rng.normal(0, std) for each noisy estimate (COM x, COM velocity, force), in
    # that order, bit for bit, and nothing is drawn for a noiseless one: a second generator of the
    # same seed, drawn so by hand, gives the same numbers and, once the sensing has settled the
    # numbers it drew ahead (after 0, 1, a block, and blocks and a part), is in the same state.
    com_std, vel_std, force_std = stds
    p = Perturbation(com_noise_std_m=com_std, com_velocity_noise_std_m_s=vel_std, force_noise_std_n=force_std, force_bias_n=0.1)
    for updates in (0, 1, Sensing.BLOCK_UPDATES, 2 * Sensing.BLOCK_UPDATES + 17):
        rng, by_hand = np.random.default_rng(7), np.random.default_rng(7)
        sensing = Sensing(p, PERIOD_S, rng)
        for i in range(updates):
            sensed = sensing.sense(_state(0.02 * i, 0.1, 0.2, 1.0))
            noise = [by_hand.normal(0.0, std) if std > 0 else 0.0 for std in stds]
            assert (sensed.com_x_m, sensed.com_vx_m_s, sensed.push_force_est_n) == (0.1 + noise[0], 0.2 + noise[1], 1.0 + 0.1 + noise[2])
        sensing.settle()
        assert rng.random() == by_hand.random()
        sensing.settle()  # again: nothing more to give back
        assert rng.random() == by_hand.random()
        # and it goes on drawing after a settle, from where the generator is now
        sensed = sensing.sense(_state(0.0, 0.1, 0.2, 1.0))
        noise = [by_hand.normal(0.0, std) if std > 0 else 0.0 for std in stds]
        assert sensed.com_x_m == 0.1 + noise[0] and sensed.push_force_est_n == 1.0 + 0.1 + noise[2]


def test_sensing_gives_the_arms_the_nominal_models_bias_forces():
    sensing = Sensing(Perturbation(robot_mass_scale=1.25), PERIOD_S, np.random.default_rng(0))
    assert np.array_equal(sensing.sense(_state(0.0, 0.0, 0.0, 0.0)).qfrc_bias, np.full(3, 2.0) / 1.25)


def _walk_force_estimates(perturbation: Perturbation) -> tuple[np.ndarray, np.ndarray]:
    """(observer's estimate, sensed estimate) over 3 s of free walking under ``perturbation``."""
    sim = _sim()
    sim.configure_obstacle(ObstacleParams(kind="none"))
    sim.perturb(perturbation, np.random.default_rng(0))
    observed, sensed = [], []
    while sim.data.time < 3.0:
        m = sim.advance()
        observed.append(m.push_force_est_n)
        sensed.append(sim.sensed.push_force_est_n)
    return np.array(observed[50:]), np.array(sensed[50:])


def test_a_heavier_robot_misleads_the_observer_that_keeps_the_nominal_model():
    nominal, _ = _walk_force_estimates(NOMINAL)
    heavy, _ = _walk_force_estimates(Perturbation(robot_mass_scale=1.2))
    assert np.abs(nominal).max() < 0.02
    assert np.abs(heavy).max() > 0.1  # the model error reads as a push (the paper's offset)


def test_the_simulated_robot_senses_through_the_perturbation():
    observed, sensed = _walk_force_estimates(Perturbation(force_bias_n=0.2))
    assert np.allclose(sensed[1:] - observed[:-1], 0.2, atol=1e-12)  # sensed at the next update


def test_nominal_perturbation_leaves_the_simulation_as_it_was():
    """After a perturbed episode, a nominal one is the unperturbed robot again (as an env reset does it)."""
    plain, perturbed = _sim(), _sim()
    perturbed.perturb(Perturbation(robot_mass_scale=0.8, floor_friction=0.5, servo_strength=1.1), np.random.default_rng(0))
    for sim in (plain, perturbed):
        sim.configure_obstacle(ObstacleParams(kind="none"))
    perturbed.perturb(NOMINAL, np.random.default_rng(0))
    assert [plain.advance() for _ in range(100)] == [perturbed.advance() for _ in range(100)]
    assert mujoco.mj_getTotalmass(perturbed.model) == mujoco.mj_getTotalmass(plain.model)
