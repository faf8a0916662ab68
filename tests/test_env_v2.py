"""LipmPush-v2: the robot as the paper's was (force offset and noise, mass error), the robust
analytic controller (tare, noise-aware contact detector, walk-on from a stop), the decisions in
the residual, every obstacle's demand from its physics."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import lipm_push_env  # noqa: F401  (registers the envs)
from lipm_push_env.control.controller import BipedController, Mode
from lipm_push_env.control.observer import ForceTare
from lipm_push_env.core.params import PushParams, Residual
from lipm_push_env.envs import outcomes
from lipm_push_env.envs.actions import ActionParams, DecisionActions, DirectDecisionActions
from lipm_push_env.envs.env import LipmPushEnv
from lipm_push_env.envs.registration import ENV_ID_V2, V2_KWARGS, V2_PUSH, V2_RANDOMIZATION, V3_SENSING, make
from lipm_push_env.envs.scenarios import Scenario
from lipm_push_env.envs.tasks import V1, V2
from lipm_push_env.sim.randomize import DRAWN_ONLY_WHERE_WIDE

ZERO = np.zeros(4, np.float32)
EXACT = {
    "force_bias_n": 0.0, "force_noise_std_n": 0.0, "robot_mass_scale": 1.0, "control_delay_s": 0.0,
    "com_noise_std_m": 0.0, "com_velocity_noise_std_m_s": 0.0, "floor_friction": 1.0, "servo_strength": 1.0,
}
"""Reset options that pin v2's randomised robot to the nominal one."""
INDEX = {e.name: i for i, e in enumerate(V2.observation.entries)}


def v2_env(**changes) -> LipmPushEnv:
    return LipmPushEnv(**{**V2_KWARGS, "reset_noise_scale": 0.0, **changes})


def play(env, options: dict, action=ZERO, seed: int = 0):
    """(periods' modes, last info, observations) of one episode of a constant action."""
    env.record_periods = True
    obs, _ = env.reset(seed=seed, options=options)
    modes, observations = [], [obs]
    while True:
        obs, _, terminated, truncated, info = env.step(np.asarray(action, np.float32))
        modes += [status.mode for _, status, _ in env.periods]
        observations.append(obs)
        if terminated or truncated:
            return modes, info, np.array(observations)


def test_v2_passes_both_checkers_without_a_warning_and_is_seeded():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = make(ENV_ID_V2)  # without Gymnasium's notice that v3 supersedes it
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []
    assert env.observation_space.shape == (31,) and env.action_space.shape == (4,)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=11)
        rows = [obs]
        rng = np.random.default_rng(3)
        for _ in range(25):
            obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
            rows.append(np.append(obs, reward))
            if terminated or truncated:
                break
        runs.append(rows)
    assert all(np.array_equal(a, b) for a, b in zip(*runs)) and len(runs[0]) == len(runs[1])
    env.close()


def test_a_zero_action_is_the_analytic_controller_and_each_entry_scales_what_it_names():
    params = ActionParams()
    decide = DecisionActions().residual
    assert decide(ZERO, params) == Residual()
    r = decide([1.0, -1.0, 1.0, -1.0], params)
    assert (r.k_arm_scale, r.l_stop_shift_m, r.give_way_scale, r.contact_threshold_scale) == (
        2.0, -0.05, params.give_way_scale_max, 1.0 / params.contact_threshold_scale_max,
    )
    with pytest.raises(ValueError, match=r"action must have shape \(4,\)"):
        decide([0.0, 0.0], params)
    with pytest.raises(ValueError, match=r"action must lie in \[-1, 1\]"):
        decide([0.0, 0.0, 1.5, 0.0], params)
    # The controller reads both thresholds through the residual at every decision.
    env = v2_env()
    env.reset(seed=0, options={"obstacle_kind": "wall", **EXACT})
    controller = env.controller
    base_gw, base_ct = controller.give_way_threshold_m, controller.contact_threshold_n
    env.step(np.array([0.0, 0.0, 1.0, -1.0], np.float32))
    assert controller.give_way_threshold_m == pytest.approx(base_gw * 8.0)
    assert controller.contact_threshold_n == pytest.approx(base_ct / 4.0)
    obs = env.step(np.array([0.0, 0.0, -1.0, 1.0], np.float32))[0]
    assert obs[INDEX["give_way_threshold_m"]] == pytest.approx(base_gw / 8.0, rel=1e-6)
    assert obs[INDEX["contact_threshold_n"]] == pytest.approx(base_ct * 4.0, rel=1e-6)


def test_direct_decisions_set_both_thresholds_over_their_ranges():
    params = ActionParams()
    low, high = (DirectDecisionActions().residual([a] * 4, params) for a in (-1.0, 1.0))
    assert (low.give_way_threshold_m, high.give_way_threshold_m) == pytest.approx(params.direct_give_way_range_m)
    assert (low.contact_threshold_n, high.contact_threshold_n) == pytest.approx(params.direct_contact_threshold_range_n)
    env = v2_env(action_mode="direct")
    env.reset(seed=0, options={"obstacle_kind": "wall", **EXACT})
    env.step(np.array([0.0, 0.0, 1.0, -1.0], np.float32))
    assert env.controller.give_way_threshold_m == pytest.approx(0.1)
    assert env.controller.contact_threshold_n == pytest.approx(0.25)
    with pytest.raises(ValueError, match="Residual.give_way_threshold_m must be None or a finite number > 0"):
        Residual(give_way_threshold_m=0.0)


def test_the_tare_measures_the_offset_and_the_noise_of_the_estimate():
    tare = ForceTare(lag=2)
    rng = np.random.default_rng(0)
    samples = 2.5 + 0.7 * rng.standard_normal(400)
    for f in samples:
        tare.offer(float(f), 0.0)  # gain 0: every sample weighs alike, the plain mean and variance
    taken = samples[:-2]  # the last two are still held back
    assert tare.samples == taken.size
    assert tare.mean_n == pytest.approx(taken.mean(), rel=1e-12)
    assert tare.variance_n2 == pytest.approx(taken.var(), rel=1e-9)
    # A sample far outside the gate is not taken; the onset of a push is held back by the lag.
    before = (tare.samples, tare.mean_n)
    tare.add(50.0, 0.1, gate_sigmas=3.0)
    assert (tare.samples, tare.mean_n) == before
    with pytest.raises(ValueError, match="ForceTare.lag must be a whole number >= 0"):
        ForceTare(-1)


@pytest.mark.parametrize(("bias", "noise"), [(3.0, 0.0), (-3.0, 0.0), (0.0, 0.8), (2.0, 0.5)])
def test_the_robust_detector_feels_the_wall_whatever_the_offset_and_noise(bias, noise):
    options = {"obstacle_kind": "wall", "contact_phase": 0.5, **EXACT, "force_bias_n": bias, "force_noise_std_n": noise}
    modes, info, observations = play(v2_env(), options)
    controller_contact = next(i for i, m in enumerate(modes) if m is not Mode.WALK)
    reference, _, _ = play(v2_env(), {**options, "force_bias_n": 0.0, "force_noise_std_n": 0.0})
    # Felt at most a few control periods after the noise-free robot feels it, never while walking free.
    assert 0 <= controller_contact - next(i for i, m in enumerate(reference) if m is not Mode.WALK) <= 4
    assert info["outcome"] == outcomes.STOPPED and info["is_success"]
    last = observations[-1]
    assert last[INDEX["push_force_tared_n"]] == pytest.approx(last[INDEX["push_force_est_n"]] - bias, abs=0.5 + 4 * noise)
    assert last[INDEX["force_noise_n"]] == pytest.approx(noise, abs=0.2 + 0.3 * noise)
    # v1's controller on the same robot: the fixed 0.5 N threshold on the raw estimate.
    v1_modes, v1_info, _ = play(LipmPushEnv(**{**V2_KWARGS, "push": {}, "reset_noise_scale": 0.0}), options)
    if bias > 0.5 or noise > 0:
        assert next(i for i, m in enumerate(v1_modes) if m is not Mode.WALK) < controller_contact - 10  # fires while walking free


def test_a_viscous_box_with_the_give_way_decision_deferred_is_walked_on_after_a_stop():
    options = {"obstacle_kind": "viscous", "damping_n_s_m": 100.0, "contact_phase": 0.6, **EXACT}
    deferred = {**V2_PUSH, "obstacle_motion_threshold_m": 0.04}
    modes, info, _ = play(v2_env(push=deferred), options)
    assert "".join("s" if m is Mode.STAND else "t" if m is Mode.PUSH_THROUGH else "." for m in modes).count("st") == 1
    assert info["outcome"] == outcomes.PUSHED_THROUGH and info["is_success"] and info["demand"] == outcomes.MUST_WALK_ON
    # Without the walk-on from a stop the robot stays: a stall at the time limit, not the end of the episode at the stop.
    modes, info, _ = play(v2_env(push={**deferred, "walk_on_from_stop": False}), options)
    assert Mode.PUSH_THROUGH not in modes and modes[-1] is Mode.STAND
    assert info["outcome"] == outcomes.STALLED and info["time_s"] == pytest.approx(8.0)


def test_a_standing_robot_walks_on_only_while_its_obstacle_keeps_yielding():
    env = v2_env()
    env.reset(seed=0, options={"obstacle_kind": "wall", **EXACT})
    controller: BipedController = env.controller
    controller._obstacle_x = 1.0
    state = env.simulation.sense()
    hand = controller._hand_front_x(state)
    controller._obstacle_x = hand - 2 * controller.give_way_threshold_m  # travelled past the threshold
    controller._hand_speed_m_s = 0.0
    assert not controller._obstacle_yields_to_standing(state)  # a deflected board has settled
    controller._hand_speed_m_s = 2 * controller.push.walk_on_speed_m_s
    assert controller._obstacle_yields_to_standing(state)
    controller._obstacle_x = hand - 0.5 * controller.give_way_threshold_m
    assert not controller._obstacle_yields_to_standing(state)
    controller._yielding = True  # a give-way decided where it could not walk on at once
    assert controller._obstacle_yields_to_standing(state)


@pytest.mark.parametrize(
    ("kind", "field", "value", "demand"),
    [
        ("viscous", "damping_n_s_m", 100.0, outcomes.MUST_WALK_ON),  # 10 N at 0.1 m/s <= 0.8 * 15 N
        ("viscous", "damping_n_s_m", 140.0, outcomes.EITHER),
        ("viscous", "damping_n_s_m", 200.0, outcomes.MUST_STOP),  # 20 N > 15 N
        ("sliding", "obstacle_mass_kg", 2.0, outcomes.MUST_WALK_ON),  # 0.5 * 2 * 9.81 = 9.8 N
        ("sliding", "obstacle_mass_kg", 4.0, outcomes.MUST_STOP),
        ("board", "stiffness_n_m", 300.0, outcomes.MUST_STOP),
        ("wall", "obstacle_mass_kg", 1.0, outcomes.MUST_STOP),
    ],
)
def test_every_obstacle_is_judged_by_its_resistance_at_the_walking_speed(kind, field, value, demand):
    scenario = Scenario(obstacle_kind=kind, friction=0.5, **{field: value})
    assert outcomes.physical_requirement(scenario, 15.0, 0.8, 0.1) == demand
    # v1's rule walks on every viscous box.
    if kind == "viscous":
        assert outcomes.scenario_requirement(scenario, 15.0, 0.8, 0.1) == outcomes.MUST_WALK_ON
    env = v2_env()
    _, info = env.reset(seed=0, options={"obstacle_kind": kind, "friction": 0.5, field: value})
    assert info["demand"] == demand


def test_the_resumable_rules_wait_for_a_walk_on_and_judge_at_the_time_limit():
    facts = outcomes.StepFacts(False, False, 1.0, False, True, 1, 0.05, 0.07, outcomes.MUST_WALK_ON, False)
    rules, params = outcomes.ResumableTaskRules(), outcomes.OutcomeParams()
    assert rules.outcome(facts, params) is None  # at rest in front of a box that must be pushed: not over yet
    assert rules.outcome(facts._replace(last_step=True), params) == outcomes.STALLED
    assert rules.truncated(outcomes.STALLED, facts._replace(last_step=True))
    walked = facts._replace(rest_time_s=0.0, steps_since_contact=3, travel_since_contact_m=0.3, last_step=True)
    assert rules.outcome(walked, params) == outcomes.PUSHED_THROUGH and rules.success(outcomes.PUSHED_THROUGH, outcomes.MUST_WALK_ON)
    stop = facts._replace(demand=outcomes.MUST_STOP)
    assert rules.outcome(stop, params) == outcomes.STOPPED and not rules.truncated(outcomes.STOPPED, stop)
    assert rules.outcome(stop._replace(gap_m=0.3), params) == outcomes.STALLED and not rules.truncated(outcomes.STALLED, stop)
    assert rules.outcome(facts._replace(collided=True), params) == outcomes.COLLIDED
    assert V1.rules.outcome(facts, params) == outcomes.STALLED  # v1 ends the episode at the stop


@pytest.mark.parametrize(
    ("key", "value"), [("force_bias_n", 2.0), ("force_noise_std_n", 0.5), ("robot_mass_scale", 1.15)]
)
def test_each_of_v2s_robot_options_acts_and_a_bad_value_names_itself(key, value):
    env = v2_env()
    base = {"obstacle_kind": "wall", "contact_phase": 0.5, **EXACT}
    _, _, nominal = play(env, base)
    _, _, perturbed = play(env, {**base, key: value})
    assert not np.array_equal(nominal[:8], perturbed[:8])
    assert env.perturbation.as_options()[key] == value
    with pytest.raises(ValueError, match=key):
        env.reset(seed=0, options={key: -1.0 if key != "force_bias_n" else math.nan})


def test_v2_draws_the_robot_from_its_wider_ranges():
    env = make(ENV_ID_V2)
    drawn = [env.reset(seed=seed)[1]["perturbation"] for seed in range(40)]
    biases = [p["force_bias_n"] for p in drawn]
    assert min(biases) < -2.0 and max(biases) > 2.0 and max(abs(b) for b in biases) <= 3.0
    assert max(p["force_noise_std_n"] for p in drawn) > 0.5
    assert min(p["robot_mass_scale"] for p in drawn) < 0.88 and max(p["robot_mass_scale"] for p in drawn) > 1.12


def test_v2_with_the_sensing_over_the_episode_draws_its_robot_as_before_and_the_rest_on_top():
    # The randomization kwarg replaces v2's whole group: v2's ranges are named again beside the new ones.
    plain = make(ENV_ID_V2)
    sensing = make(ENV_ID_V2, randomization={**V2_RANDOMIZATION, **V3_SENSING})
    for seed in range(6):
        before, after = plain.reset(seed=seed)[1]["perturbation"], sensing.reset(seed=seed)[1]["perturbation"]
        new = DRAWN_ONLY_WHERE_WIDE
        assert {k: v for k, v in after.items() if k not in new} == {k: v for k, v in before.items() if k not in new}
        assert (before["force_drift_n_s"], before["impact_spike_n"]) == (0.0, 0.0)
        assert after["force_drift_n_s"] != 0.0 and after["impact_spike_n"] > 0.0
        assert sensing.unwrapped.perturbation.impact_time_constant_s == after["impact_time_constant_s"]


def test_v0_and_v1_keep_the_fixed_detector_and_stay_where_they_are():
    assert not PushParams().robust_detection and not PushParams().walk_on_from_stop
    assert PushParams(**V2_PUSH).robust_detection
    with pytest.raises(ValueError, match="PushParams.persistence_updates must be a whole number"):
        PushParams(persistence_updates=1.5)
