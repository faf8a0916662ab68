"""Domain randomisation: draws, pinning, the physics it changes and the sensing it perturbs."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from lipm_push_env.control.controller import RobotState
from lipm_push_env.robot.names import FLOOR_GEOM, LEG_ACTUATORS, sole_geom
from lipm_push_env.core.params import ObstacleParams
from lipm_push_env.envs.registration import V3_SENSING
from lipm_push_env.sim.randomize import (
    DRAWN_ONLY_WHERE_WIDE,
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


# -- the sensing over the episode: drift, impact pulse, delay ------------------------------------


def _old_draw(rng: np.random.Generator, ranges: RandomizationRanges) -> dict[str, float]:
    """v1's and v2's draw, by hand: the eight fields they had, one number each, in field order."""
    values = {}
    for key in PERTURBATION_KEYS[:8]:
        low, high = getattr(ranges, RANGE_FIELDS[key])
        if key == "control_delay_s":
            values[key] = int(rng.integers(round(low / PERIOD_S), round(high / PERIOD_S) + 1)) * PERIOD_S
        else:
            values[key] = float(rng.uniform(low, high))
    return values


@pytest.mark.parametrize("widened", [{}, {"force_bias_range_n": (-3.0, 3.0), "force_noise_std_range_n": (0.0, 0.8)}])
def test_the_new_fields_off_draw_nothing_and_leave_the_old_draws_as_they_were(widened):
    ranges = RandomizationRanges(**widened)
    rng, by_hand = np.random.default_rng(11), np.random.default_rng(11)
    drawn = draw(rng, ranges, PERIOD_S)
    assert {k: getattr(drawn, k) for k in PERTURBATION_KEYS[:8]} == _old_draw(by_hand, ranges)
    assert rng.random() == by_hand.random()  # the generator is where the old draw left it
    assert (drawn.force_drift_n_s, drawn.impact_spike_n, drawn.impact_time_constant_s) == (0.0, 0.0, 0.02)
    assert dataclasses.replace(drawn, control_delay_s=0.0, force_noise_std_n=0.0, force_bias_n=0.0, com_noise_std_m=0.0,
                               com_velocity_noise_std_m_s=0.0, robot_mass_scale=1.0).senses_exactly


def test_the_v3_sensing_draws_are_seeded_after_the_old_fields_and_fill_their_ranges():
    ranges = RandomizationRanges(**V3_SENSING)
    assert draw(np.random.default_rng(5), ranges, PERIOD_S) == draw(np.random.default_rng(5), ranges, PERIOD_S)
    old = draw(np.random.default_rng(5), RandomizationRanges(), PERIOD_S)
    new = draw(np.random.default_rng(5), ranges, PERIOD_S)
    assert all(getattr(new, k) == getattr(old, k) for k in PERTURBATION_KEYS[:8])
    rng = np.random.default_rng(0)
    draws = [draw(rng, ranges, PERIOD_S) for _ in range(400)]
    for key in DRAWN_ONLY_WHERE_WIDE:
        low, high = getattr(ranges, RANGE_FIELDS[key])
        values = np.array([getattr(p, key) for p in draws])
        assert low <= values.min() < low + 0.1 * (high - low) and high - 0.1 * (high - low) < values.max() <= high, key


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Perturbation(impact_time_constant_s=-0.01), "Perturbation.impact_time_constant_s must be > 0"),
        (lambda: Perturbation(impact_spike_n=-1.0), "Perturbation.impact_spike_n must be >= 0"),
        (lambda: Perturbation(force_drift_n_s=math.inf), "Perturbation.force_drift_n_s must be finite"),
        (lambda: RandomizationRanges(force_drift_range_n_s=(0.05, -0.05)), "RandomizationRanges.force_drift_range_n_s must have low <= high"),
        (lambda: RandomizationRanges(impact_spike_range_n=(4.0, 2.0)), "RandomizationRanges.impact_spike_range_n must have low <= high"),
        (lambda: RandomizationRanges(impact_time_constant_range_s=(0.0, 0.02)), "RandomizationRanges.impact_time_constant_range_s must be > 0"),
    ],
)
def test_bad_sensing_values_raise_naming_the_field(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_sensing_drifts_as_a_ramp_and_pulses_at_the_touch_of_the_estimates_time():
    p = Perturbation(control_delay_s=PERIOD_S, force_drift_n_s=0.05, impact_spike_n=3.0, impact_time_constant_s=0.02)
    sensing = Sensing(p, PERIOD_S, np.random.default_rng(0))
    t0 = 1.0
    forces = []
    for i in range(8):
        t = t0 + PERIOD_S * i
        if i == 3:
            assert sensing.awaits_touch
            sensing.touch(t)
            sensing.touch(t + 1.0)  # only the first touch starts the pulse
        forces.append(sensing.sense(_state(t, 0.0, 0.0, 2.0)).push_force_est_n)
    assert not sensing.awaits_touch and sensing.touch_s == t0 + 3 * PERIOD_S
    # One period late (the delay): the ramp from the first update, the pulse from the touch's update on.
    for i, force in enumerate(forces):
        age = max(i - 1, 0) * PERIOD_S
        since = age - 3 * PERIOD_S
        expected = 2.0 + 0.05 * age + (3.0 * math.exp(-since / 0.02) if since >= -1e-12 else 0.0)
        assert force == pytest.approx(expected, abs=1e-12), i


def _walk_force_log(perturbation: Perturbation, obstacle: ObstacleParams, seconds: float) -> dict[str, np.ndarray]:
    """Each update's time, the observers' estimate it sensed (undelayed, unperturbed) and the sensed
    one; the true push of the period before it."""
    sim = _sim()
    sim.configure_obstacle(obstacle)
    sim.perturb(perturbation, np.random.default_rng(0))
    log = {"time": [], "observed": [], "sensed": [], "true": []}
    observed = true = 0.0
    while sim.data.time < seconds:
        log["time"].append(sim.data.time)
        m = sim.advance()  # senses the last period's estimate, then runs this one
        log["observed"].append(observed)
        log["sensed"].append(sim.sensed.push_force_est_n)
        log["true"].append(true)
        observed, true = m.push_force_est_n, m.push_force_true_n
    log = {k: np.array(v) for k, v in log.items()}
    log["touch_s"] = sim._sensing.touch_s if sim._sensing is not None else math.nan
    return log


def test_the_simulated_drift_is_a_ramp_from_the_first_update():
    log = _walk_force_log(Perturbation(force_drift_n_s=0.05, force_bias_n=0.1), ObstacleParams(kind="none"), 3.0)
    error = log["sensed"] - log["observed"]
    assert np.allclose(error, 0.1 + 0.05 * (log["time"] - log["time"][0]), atol=1e-12)
    assert np.polyfit(log["time"], error, 1)[0] == pytest.approx(0.05, rel=1e-9)


def test_the_simulated_delay_shifts_the_estimate_by_whole_periods():
    log = _walk_force_log(Perturbation(control_delay_s=2 * PERIOD_S), ObstacleParams(kind="none"), 2.0)
    assert np.array_equal(log["sensed"][2:], log["observed"][:-2])


def test_the_simulated_impact_pulse_starts_at_the_physical_touch_and_decays():
    from lipm_push_env.experiments.reproduce import Experiment, wall_position

    wall = ObstacleParams(kind="wall", x_m=wall_position(Experiment(n_steps=6, touch_time_s=4.53)))
    p = Perturbation(impact_spike_n=3.0, impact_time_constant_s=0.03)
    log = _walk_force_log(p, wall, 5.5)
    touch = log["touch_s"]
    first_true = log["time"][np.argmax(log["true"] > 0)]
    assert 4.4 < touch <= first_true  # the physics' contact, not the estimate's threshold
    error = log["sensed"] - log["observed"]
    since = log["time"] - touch
    expected = np.where(since >= -1e-9, 3.0 * np.exp(-np.clip(since, 0.0, None) / 0.03), 0.0)
    assert np.allclose(error, expected, atol=1e-12)
    assert error[np.isclose(since, 0.0)] == pytest.approx([3.0])
    # Off, the same walk senses the observers' estimate itself (and no sensing is built).
    plain = _walk_force_log(Perturbation(impact_time_constant_s=0.03), wall, 5.5)
    assert np.array_equal(plain["sensed"], plain["observed"]) and math.isnan(plain["touch_s"])
