"""LipmPush-v0: registration, the checkers, determinism, reset options, actions, the residual's effect,
pickling, vector envs, outcomes and rewards, and the evaluation's episode function."""

from __future__ import annotations

import functools
import math
import os
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from lipm_push_env.envs import env as env_module
from lipm_push_env.experiments import episodes
from lipm_push_env.envs.actions import ActionParams, ResidualActions
from lipm_push_env.envs.env import ENV_ID, ENV_ID_V1, EpisodeParams, LipmPushEnv
from lipm_push_env.envs.observations import OBSERVATIONS
from lipm_push_env.envs.rewards import REWARD_TERMS, RewardParams, reward_terms
from lipm_push_env.envs.tasks import V0, V1
from lipm_push_env.robot.model import asset_path
from lipm_push_env.core.params import GaitParams, ObstacleParams, PushParams, Residual, SimParams
from lipm_push_env.envs.outcomes import OUTCOMES
from lipm_push_env.experiments.results import EpisodeResult
from lipm_push_env.envs.scenarios import SCENARIO_KEYS, Scenario
from lipm_push_env.sim.simulation import Simulation

ZERO = np.zeros(2, dtype=np.float32)
WALL = {"obstacle_kind": "wall", "contact_phase": 0.5}
OBS_INDEX = {e.name: i for i, e in enumerate(OBSERVATIONS)}


def run(env: gym.Env, seed: int, options=None, actions=None, max_steps: int = 1000):
    """One episode: the reset observation, then (obs, reward, terminated, truncated, info) per step."""
    obs, info = env.reset(seed=seed, options=options)
    rows = []
    for i in range(max_steps):
        action = ZERO if actions is None else actions(i, obs)
        row = env.step(action)
        rows.append(row)
        obs = row[0]
        if row[2] or row[3]:
            break
    return obs, rows


def same_rows(a, b) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(x[0], y[0]) and x[1:4] == y[1:4] and x[4] == y[4] for x, y in zip(a, b)
    )


@pytest.fixture(scope="module")
def env():
    environment = gym.make(ENV_ID)
    yield environment
    environment.close()


@pytest.fixture(scope="module")
def quiet_env():
    """No reset noise: runs comparable across seeds and with the controller alone."""
    environment = LipmPushEnv(reset_noise_scale=0.0)
    yield environment
    environment.close()


# --- registration and the checkers ---------------------------------------------------------------


def test_import_registers_the_env_with_a_time_limit():
    spec = gym.spec(ENV_ID)
    assert spec.entry_point == "lipm_push_env.envs.env:LipmPushEnv"
    assert spec.max_episode_steps == env_module.MAX_EPISODE_STEPS


def test_make_with_the_module_prefix_needs_no_prior_import():
    code = "import gymnasium, sys; e = gymnasium.make('lipm_push_env:LipmPush-v0'); print(e.spec.max_episode_steps)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=os.getcwd())
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(env_module.MAX_EPISODE_STEPS)


@pytest.mark.parametrize("env_id", [ENV_ID, ENV_ID_V1])
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id):
    environment, other = gym.make(env_id), gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # The render modes are checked in test_env_render.py, where a missing GL is a skip, not a failure.
        check_env(environment.unwrapped, skip_render_check=True)
        sb3_check_env(other.unwrapped, warn=True)


def test_v1_is_registered_beside_v0_which_gymnasium_reports_as_superseded():
    assert gym.spec(ENV_ID_V1).entry_point == gym.spec(ENV_ID).entry_point
    assert gym.spec(ENV_ID_V1).max_episode_steps == gym.spec(ENV_ID).max_episode_steps
    with pytest.warns(DeprecationWarning, match="LipmPush-v0 is out of date"):
        gym.make(ENV_ID).close()


def test_spaces_are_float32_with_finite_bounds_and_a_documented_entry_each(env):
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    space = env.observation_space
    assert space.dtype == np.float32 and space.shape == (len(OBSERVATIONS),)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high)) and np.all(space.low < space.high)
    doc = LipmPushEnv.__doc__
    for section in ("Description", "Action Space", "Observation Space", "Rewards", "Starting State", "Episode End", "Arguments", "Version History"):
        assert f"## {section}" in doc
    assert all(f"| {e.name} |" in doc for e in OBSERVATIONS)
    assert all(f"| {name} |" in doc for name in ("control_periods_per_step", "reset_noise_scale", "k_arm_scale_max", "ctrl_cost_weight"))


def test_no_obstacle_parameter_leaks_into_the_observation_before_contact(quiet_env):
    """Before the hand touches, wall and boxes of any mass, friction and damping look the same."""
    runs = [
        run(quiet_env, 0, {"obstacle_kind": kind, "obstacle_mass_kg": mass, "friction": mu, "damping_n_s_m": c, "contact_phase": 0.5}, max_steps=15)[1]
        for kind, mass, mu, c in (("wall", 5.0, 0.3, 20.0), ("sliding", 19.0, 0.05, 5.0), ("viscous", 1.0, 0.6, 80.0))
    ]
    before = [[row[0] for row in rows if not row[4]["contact"]] for rows in runs]
    assert len(before[0]) >= 10
    for other in before[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(before[0], other))


def test_render_fps_follows_the_env_step():
    environment = LipmPushEnv(control_periods_per_step=10)
    assert environment.dt == pytest.approx(0.2) and environment.metadata["render_fps"] == pytest.approx(5.0)
    assert LipmPushEnv().metadata["render_fps"] == pytest.approx(10.0)
    fast = LipmPushEnv(sim=SimParams(control_rate_hz=100.0), control_periods_per_step=2)
    assert fast.dt == pytest.approx(0.02) and fast.metadata["render_fps"] == pytest.approx(50.0)


# --- determinism, reset noise and options -----------------------------------------------------------


def random_actions(seed: int):
    rng = np.random.default_rng(seed)
    return lambda i, obs: rng.uniform(-1, 1, 2).astype(np.float32)


def test_same_seed_gives_identical_trajectories_in_fresh_and_reused_envs(env):
    first = run(env, 7, actions=random_actions(1))
    run(env, 8, {"obstacle_kind": "sliding"})  # another episode in between
    again = run(env, 7, actions=random_actions(1))
    fresh = run(gym.make(ENV_ID), 7, actions=random_actions(1))
    assert np.array_equal(first[0], again[0]) and same_rows(first[1], again[1]) and same_rows(first[1], fresh[1])
    other = run(env, 9, actions=random_actions(1))
    assert not same_rows(first[1], other[1])


def test_reset_noise_is_seeded_and_bounded_by_its_scale():
    options = {**WALL, "obstacle_mass_kg": 5.0}
    quiet = LipmPushEnv(reset_noise_scale=0.0)
    noisy = LipmPushEnv(reset_noise_scale=1e-3)
    qpos = {}
    for name, environment in (("quiet", quiet), ("noisy", noisy)):
        for seed in (1, 2):
            environment.reset(seed=seed, options=options)
            qpos[name, seed] = environment.simulation.data.qpos.copy()
    assert np.array_equal(qpos["quiet", 1], qpos["quiet", 2])
    difference = qpos["noisy", 1] - qpos["quiet", 1]
    assert 0 < np.max(np.abs(difference)) <= 1e-3 and not np.array_equal(qpos["noisy", 1], qpos["noisy", 2])
    assert difference[quiet.simulation.biped.obstacle_qpos] == 0.0


@pytest.mark.parametrize(
    "key, value",
    [("obstacle_kind", "viscous"), ("obstacle_mass_kg", 12.5), ("friction", 0.42), ("damping_n_s_m", 33.0), ("contact_phase", 0.25)],
)
def test_each_reset_option_pins_its_scenario_value(env, key, value):
    _, info = env.reset(seed=3, options={key: value})
    assert info["scenario"][key] == value and getattr(env.unwrapped.scenario, key) == value
    _, other = env.reset(seed=3)
    assert {k: v for k, v in other["scenario"].items() if k != key} == {k: v for k, v in info["scenario"].items() if k != key}


def test_options_reach_the_obstacle_by_kind():
    environment = LipmPushEnv()
    scenario = {"obstacle_mass_kg": 7.0, "friction": 0.2, "damping_n_s_m": 40.0, "contact_phase": 0.5}
    expected = {"wall": (0.0, 0.0), "sliding": (0.2, 0.0), "viscous": (0.0, 40.0)}
    for kind, (friction, damping) in expected.items():
        environment.reset(seed=0, options={**scenario, "obstacle_kind": kind})
        obstacle = environment.obstacle
        assert (obstacle.kind, obstacle.mass_kg, obstacle.friction, obstacle.damping_n_s_per_m) == (kind, 7.0, friction, damping)
        model, b = environment.simulation.model, environment.simulation.biped
        assert model.dof_damping[b.obstacle_dof] == damping
        assert model.dof_frictionloss[b.obstacle_dof] == pytest.approx(friction * 7.0 * 9.81)


@pytest.mark.parametrize("phase", [0.1, 0.5, 0.9])
def test_the_hand_touches_at_the_pinned_contact_phase(quiet_env, phase):
    """The first true hand-obstacle force appears at phase * T into the contact step (to one control period)."""
    quiet_env.record_periods = True
    try:
        quiet_env.reset(seed=0, options={**WALL, "contact_phase": phase})
        touch = math.nan
        for _ in range(40):
            quiet_env.step(ZERO)
            hits = [m.time_s for m, _, _ in quiet_env.periods if m.push_force_true_n > 0]
            if hits:
                touch = hits[0]
                break
    finally:
        quiet_env.record_periods = False
    step = quiet_env.simulation.plan.steps[quiet_env.episode.contact_step]
    expected = step.t_start_s + phase * step.duration_s
    period = 1.0 / quiet_env.sim_params.control_rate_hz
    assert expected - period <= touch <= expected + 2 * period


def test_start_from_standing_starts_at_rest_at_time_zero():
    environment = LipmPushEnv(reset_noise_scale=0.0)
    obs, info = environment.reset(seed=0, options={**WALL, "start_from_standing": True})
    period = 1.0 / environment.sim_params.control_rate_hz
    assert environment.start_time_s < period + 1e-9 and info["time_s"] == 0.0
    assert abs(obs[OBS_INDEX["cog_vx_m_s"]]) < 0.01 and obs[OBS_INDEX["double_support"]] == 1.0
    walking, _ = environment.reset(seed=0, options=WALL)
    assert environment.start_time_s == pytest.approx(
        environment.simulation.plan.steps[environment.episode.contact_step].t_start_s - environment.episode.lead_in_s, abs=0.01
    )
    assert walking[OBS_INDEX["cog_vx_m_s"]] > 0.05


@pytest.mark.parametrize(
    "options, message",
    [
        ({"mass": 3.0}, r"unknown reset option\(s\) \['mass'\]"),
        ({"obstacle_kind": "glass"}, "obstacle_kind must be one of"),
        ({"contact_phase": 1.5}, "contact_phase must be <= 1"),
        ({"obstacle_mass_kg": -2.0}, "obstacle_mass_kg must be > 0"),
        ({"friction": "high"}, "friction must be a number"),
        ({"start_from_standing": "yes"}, "start_from_standing must be True or False"),
        ({"obstacle_kind": "sliding", "friction": 0.0}, "friction must be > 0 for a sliding box"),
        ([("contact_phase", 0.5)], "options must be a mapping"),
    ],
)
def test_bad_reset_options_raise_value_errors_naming_the_problem(env, options, message):
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


# --- actions and the residual -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(3, np.float32), r"shape \(2,\)"),
        (np.zeros((1, 2), np.float32), r"shape \(2,\)"),
        (np.array([np.nan, 0.0], np.float32), "finite"),
        (np.array([0.0, 1.5], np.float32), r"\[-1, 1\]"),
        (np.array([-1.01, 0.0]), r"\[-1, 1\]"),
    ],
)
def test_bad_actions_raise_clear_errors(quiet_env, action, message):
    quiet_env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        quiet_env.step(action)


def test_step_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="reset"):
        LipmPushEnv().step(ZERO)


def test_action_mapping_is_exactly_the_analytic_controller_at_zero_and_never_negative():
    params = ActionParams(k_arm_scale_max=2.0, l_stop_shift_max_m=0.05)
    residual = ResidualActions().residual
    assert residual(ZERO, params) == Residual()
    assert residual([1.0, -1.0], params) == Residual(k_arm_scale=2.0, l_stop_shift_m=-0.05)
    assert residual([-1.0, 0.5], params).k_arm_scale == pytest.approx(0.5)
    scales = [residual([a, 0.0], params).k_arm_scale for a in np.linspace(-1, 1, 21)]
    assert min(scales) > 0 and np.all(np.diff(scales) > 0)


def contact_run(action: np.ndarray, phase: float = 0.8):
    """A wall episode with a constant action, no reset noise: the env and, per control period,
    (measurement, controller status, measured ankle x of both feet)."""
    environment = LipmPushEnv(reset_noise_scale=0.0)
    environment.record_periods = True
    environment.reset(seed=0, options={**WALL, "contact_phase": phase})
    log = []
    done = False
    while not done:
        _, _, terminated, truncated, _ = environment.step(action)
        ankles = environment.controller.ankles_x(environment.simulation.data.qpos)
        log += [(m, s, ankles) for m, s, _ in environment.periods]
        done = terminated or truncated
    return environment, log


def controller_alone(environment: LipmPushEnv, periods: int):
    """The simulation run by hand, as a script would: walk from standing with no obstacle, put the
    episode's obstacle in place at the episode's start time, then ``periods`` control periods."""
    sim = Simulation(n_steps=environment.episode.walk_steps)
    sim.reset_standing()
    sim.configure_obstacle(ObstacleParams(kind="none"))
    while sim.measure().time_s < environment.start_time_s - 1e-9:
        sim.advance()
    sim.configure_obstacle(environment.obstacle)
    return [sim.advance() for _ in range(periods)]


def test_zero_action_trajectory_is_bit_identical_to_the_controller_alone():
    environment, log = contact_run(ZERO, phase=0.7)
    assert log[-1][1].contact  # the comparison covers the contact and the stop
    assert [m for m, _, _ in log] == controller_alone(environment, len(log))


def test_k_arm_scale_multiplies_the_arm_spring_and_the_push_after_contact():
    _, base = contact_run(ZERO)
    _, stiff = contact_run(np.array([1.0, 0.0], np.float32))
    status = stiff[-1][1]
    assert status.k_arm_used_n_m == pytest.approx(2.0 * status.k_arm_n_m, rel=1e-12)
    assert base[-1][1].k_arm_used_n_m == base[-1][1].k_arm_n_m
    contact = next(i for i, (_, s, _) in enumerate(base) if s.contact)
    # Before contact the action has no effect; after it the stiffer spring pushes harder.
    assert [m for m, _, _ in base[:contact]] == [m for m, _, _ in stiff[:contact]]
    window = slice(contact, contact + 40)
    push = [np.mean([m.push_force_true_n for m, _, _ in log[window]]) for log in (base, stiff)]
    assert push[1] > 1.2 * push[0] > 0


def test_l_stop_shift_moves_the_landing_foot_by_the_shift():
    """A shift of 0.4 x 0.05 m: the planned foothold moves by exactly that, the measured one about as much
    (the servos place the foot within a few millimetres; larger shifts here end in a collision or a slip)."""
    base_env, base = contact_run(ZERO)
    far_env, far = contact_run(np.array([0.0, 0.4], np.float32))
    plan = base[-1][1].stop_plan
    assert plan is not None and plan.mode == "step", "the scenario must stop with a step to test l_stop"
    shift = float(np.float32(0.4)) * far_env.action_params.l_stop_shift_max_m
    assert far[-1][1].l_stop_used_m - far[-1][1].l_stop_m == pytest.approx(shift, abs=1e-12)
    steps = [e.simulation.plan.steps[e.episode.contact_step] for e in (base_env, far_env)]
    assert steps[1].landing_x - steps[0].landing_x == pytest.approx(shift, abs=1e-9)
    # The swing foot's measured ankle 0.1 s after the contact step ends, when it is on the floor.
    landed = []
    for step, log in zip(steps, (base, far)):
        _, _, ankles = next(row for row in log if row[0].time_s >= step.t_end_s + 0.1)
        landed.append(ankles[("left", "right").index(step.swing)])
    assert 0.5 * shift < landed[1] - landed[0] < 1.5 * shift


# --- outcomes and rewards -----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["wall", "sliding", "viscous"])
def test_an_episode_ends_with_an_outcome_and_rewards_sum_from_their_terms(env, kind):
    _, rows = run(env, 11, {"obstacle_kind": kind})
    for _, reward, _, _, info in rows:
        assert reward == pytest.approx(sum(info[name] for name in REWARD_TERMS), abs=1e-12)
        assert info["outcome"] in OUTCOMES and set(info["scenario"]) == set(SCENARIO_KEYS)
        assert math.isfinite(info["zmp_margin_m"]) or info["zmp_margin_m"] == -math.inf
    *_, (_, _, terminated, truncated, info) = rows
    assert terminated or truncated
    if terminated:
        assert info["outcome"] != "timeout"
        assert info["is_success"] == (info["outcome"] in ("stopped", "pushed_through"))
    else:
        assert info["outcome"] == "timeout" and not info["is_success"]
    assert not any(row[4]["is_success"] for row in rows[:-1])


def test_wall_episode_with_the_analytic_controller_stops_short_of_the_wall(quiet_env):
    _, rows = run(quiet_env, 0, WALL)
    info = rows[-1][4]
    assert info["outcome"] == "stopped" and info["is_success"] and rows[-1][2]
    assert 0 < info["gap_m"] < 0.12
    assert info["reward_success"] == RewardParams().success_reward
    assert info["reward_gap"] == pytest.approx(-RewardParams().gap_weight * abs(info["gap_m"] - RewardParams().gap_target_m))


def test_a_foothold_far_too_short_ends_in_a_collision(quiet_env):
    """l_stop 5 cm short of eq. 29's: the COG runs on and the body hits the wall."""
    _, rows = run(quiet_env, 0, {**WALL, "contact_phase": 0.8}, actions=lambda i, obs: np.array([0.0, -1.0], np.float32))
    _, reward, terminated, _, info = rows[-1]
    assert terminated and info["outcome"] == "collided" and not info["is_success"]
    assert info["reward_collision"] == -RewardParams().collision_penalty and reward < -RewardParams().collision_penalty / 2


def test_reward_terms_follow_their_documented_formulas():
    w = RewardParams()
    action = np.array([0.5, -1.0])
    terms = reward_terms("stopped", True, 0.02, action, 0.08, w)
    assert terms["reward_success"] == w.success_reward and terms["reward_collision"] == terms["reward_fall"] == 0.0
    assert terms["reward_zmp"] == pytest.approx(w.zmp_margin_weight * 0.02 / w.zmp_margin_scale_m)
    assert terms["reward_ctrl"] == pytest.approx(-w.ctrl_cost_weight * 1.25)
    assert terms["reward_gap"] == pytest.approx(-w.gap_weight * 0.03)
    crash = reward_terms("collided", False, -math.inf, np.zeros(2), -0.01, w)
    assert crash["reward_collision"] == -w.collision_penalty and crash["reward_zmp"] == -w.zmp_margin_weight
    assert crash["reward_success"] == crash["reward_gap"] == 0.0
    assert reward_terms("fell", False, 1.0, np.zeros(2), 0.0, w)["reward_fall"] == -w.fall_penalty
    assert reward_terms(None, False, 1.0, np.zeros(2), 0.0, w)["reward_zmp"] == w.zmp_margin_weight
    paying = RewardParams(stall_penalty=5.0, timeout_penalty=3.0)
    for outcome, stall, timeout in (("stalled", -5.0, 0.0), ("timeout", 0.0, -3.0), ("stopped", 0.0, 0.0), (None, 0.0, 0.0)):
        terms = reward_terms(outcome, False, 1.0, np.zeros(2), 0.05, paying)
        assert (terms["reward_stall"], terms["reward_timeout"]) == (stall, timeout), outcome


# --- construction, pickling and vector envs -------------------------------------------------------------


def test_parameter_sets_take_mappings_and_bad_kwargs_raise_naming_the_field():
    environment = LipmPushEnv(
        gait={"step_period_s": 0.9}, scenario_ranges={"contact_phase_range": [0.2, 0.3]}, xml_file=asset_path()
    )
    assert environment.gait == GaitParams(step_period_s=0.9)
    _, info = environment.reset(seed=0)
    assert 0.2 <= info["scenario"]["contact_phase"] <= 0.3
    for kwargs, message in (
        ({"gait": {"stride": 0.1}}, r"gait: unknown field\(s\) \['stride'\]"),
        ({"control_periods_per_step": 0}, "EpisodeParams.control_periods_per_step must be >= 1"),
        ({"k_arm_scale_max": 0.5}, "ActionParams.k_arm_scale_max must be > 1"),
        ({"ctrl_cost_weight": -1.0}, "RewardParams.ctrl_cost_weight must be >= 0"),
        ({"render_mode": "ascii"}, "render_mode must be one of"),
        ({"xml_file": "other.xml"}, "xml_file must be None or"),
        ({"push": 3}, "push must be a PushParams"),
    ):
        with pytest.raises(ValueError, match=message):
            LipmPushEnv(**kwargs)


def test_pickle_round_trip_rebuilds_an_equivalent_env():
    original = LipmPushEnv(ctrl_cost_weight=0.05, push=PushParams(f_max_n=12.0))
    copy = pickle.loads(pickle.dumps(original))
    assert copy.rewards == original.rewards and copy.push == original.push
    assert same_rows(run(original, 5, actions=random_actions(2))[1], run(copy, 5, actions=random_actions(2))[1])
    assert same_rows(run(original, 5)[1], run(pickle.loads(pickle.dumps(original)), 5)[1])


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_with_four_envs(mode):
    vec = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode=mode)
    try:
        obs, info = vec.reset(seed=21)
        assert obs.shape == (4, len(OBSERVATIONS)) and obs.dtype == np.float32
        assert len(set(info["scenario"]["contact_phase"].tolist())) == 4  # each env draws its own scenario
        actions = np.zeros((4, 2), np.float32)
        for _ in range(5):
            obs, reward, terminated, truncated, info = vec.step(actions)
        assert obs.shape == (4, len(OBSERVATIONS)) and reward.shape == (4,)
        single = gym.make(ENV_ID)
        expected, _ = single.reset(seed=22)  # env 1 of the vector env got seed 21 + 1
        for _ in range(5):
            expected = single.step(ZERO)[0]
        assert np.array_equal(obs[1], expected)
    finally:
        vec.close()


# --- the evaluation's episode function -----------------------------------------------------------------


SCENARIO = Scenario(obstacle_kind="wall", contact_phase=0.6)


def test_episode_function_runs_the_analytic_and_no_arm_policies_deterministically():
    analytic = episodes.run_episode("analytic", SCENARIO, 1_000_003, True)
    assert isinstance(analytic, EpisodeResult) and analytic.scenario == SCENARIO and analytic.seed == 1_000_003
    assert analytic.outcome in OUTCOMES and analytic.episode_steps > 0 and analytic.max_push_force_n > 0
    trajectory = analytic.trajectory
    assert len(trajectory["t_s"]) == analytic.episode_steps * EpisodeParams().control_periods_per_step
    assert 0 < float(trajectory["contact_time_s"]) < analytic.sim_time_s
    assert episodes.run_episode("analytic", SCENARIO, 1_000_003, False) == analytic
    no_arm = episodes.run_episode("no_arm", SCENARIO, 1_000_003, False)
    assert no_arm.max_push_force_n < analytic.max_push_force_n
    with pytest.raises(ValueError, match="policy_name must be one of"):
        episodes.run_episode("random", SCENARIO, 0, False)


def test_untrained_residual_policy_with_a_zeroed_head_is_the_analytic_controller(tmp_path, monkeypatch):
    from lipm_push_env.experiments import training
    from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATH, load_config

    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID).quick()
    venv = training.build_vec_env(config, seed=0)
    model = training.build_model(config, venv, seed=0, tensorboard_log=None)
    model.save(tmp_path / training.MODEL_FILE)
    venv.save(str(tmp_path / training.VECNORMALIZE_FILE))
    venv.close()
    residual_fn = functools.partial(episodes.run_episode, model_dir=tmp_path)
    residual = residual_fn("residual", SCENARIO, 1_000_004, False)
    analytic = episodes.run_episode("analytic", SCENARIO, 1_000_004, False)
    fields = {k: v for k, v in residual.to_record().items() if k != "policy"}
    assert fields == {k: v for k, v in analytic.to_record().items() if k != "policy"}
    monkeypatch.setenv(episodes.MODEL_DIR_ENV, str(tmp_path))
    assert episodes.run_episode("residual", SCENARIO, 1_000_004, False) == residual
    monkeypatch.delenv(episodes.MODEL_DIR_ENV)
    with pytest.raises(ValueError, match="model directory"):
        episodes.run_episode("residual", SCENARIO, 1_000_004, False)


# --- Gymnasium MuJoCo conventions -------------------------------------------------------------------


def test_model_data_and_frame_skip_follow_gymnasiums_mujoco_envs():
    environment = gym.make(ENV_ID)
    env = environment.unwrapped
    environment.reset(seed=0)
    model, data = env.model, env.data
    assert isinstance(model, mujoco.MjModel) and isinstance(data, mujoco.MjData)
    assert env.frame_skip == env.episode.control_periods_per_step * env.sim_params.steps_per_control == 50
    assert env.dt == model.opt.timestep * env.frame_skip
    # The live data: one step advances its clock by dt, and a reset keeps the same object.
    t0 = data.time
    environment.step(ZERO)
    assert data.time == pytest.approx(t0 + env.dt, abs=1e-9)
    environment.reset(seed=1)
    assert env.data is data and env.model is model
    # Users look bodies up by name on the live model and read the state from the live data.
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "lower_body")
    assert data.xpos[pelvis, 2] > 0.5 and data.qpos.shape == (model.nq,)
    environment.close()


@pytest.mark.parametrize("rules", [V0.rules, V1.rules])
def test_the_env_truncates_itself_at_its_time_limit_as_a_timeout(rules):
    environment = LipmPushEnv(time_limit_steps=3, task=V0.replace(rules=rules))
    environment.reset(seed=0, options=WALL)
    rows = [environment.step(ZERO) for _ in range(3)]
    assert [r[3] for r in rows] == [False, False, True] and not any(r[2] for r in rows)
    assert rows[-1][4]["outcome"] == "timeout" and not rows[-1][4]["is_success"] and rows[-1][4]["is_safe"]
    assert [r[4]["reward_timeout"] for r in rows] == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="time_limit_steps must be >= 1"):
        LipmPushEnv(time_limit_steps=0)
    # A timeout penalty is paid once, on the step that reaches the limit.
    penalised = LipmPushEnv(time_limit_steps=3, task=V0.replace(rules=rules), timeout_penalty=4.0)
    penalised.reset(seed=0, options=WALL)
    again = [penalised.step(ZERO) for _ in range(3)]
    assert [r[4]["reward_timeout"] for r in again] == [0.0, 0.0, -4.0]
    assert [r[1] for r in again] == pytest.approx([rows[0][1], rows[1][1], rows[2][1] - 4.0], abs=1e-12)
    with pytest.raises(ValueError, match="timeout_penalty must be >= 0"):
        LipmPushEnv(timeout_penalty=-1.0)
