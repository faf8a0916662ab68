"""LipmPush-v1: the residual at every decision, the response observation, the task's success, the
board and the randomisation, on the simulated robot."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from lipm_push_env.envs.env import ENV_ID_V1, LipmPushEnv
from lipm_push_env.envs.tasks import V1
from lipm_push_env.sim.randomize import NOMINAL, PERTURBATION_KEYS
from lipm_push_env.core.params import Residual
from lipm_push_env.envs.registration import V1_KWARGS

ZERO = np.zeros(2, dtype=np.float32)
NOMINAL_OPTIONS = NOMINAL.as_options()
V1_INDEX = {e.name: i for i, e in enumerate(V1.observation.entries)}


def v1_env(**changes) -> LipmPushEnv:
    """The v1 env without reset noise (runs comparable across settings)."""
    return LipmPushEnv(**{**V1_KWARGS, "reset_noise_scale": 0.0, **changes})


def episode(env: LipmPushEnv, options: dict, policy=lambda obs: ZERO, seed: int = 0):
    """Per step (obs before the step, action, obs after, reward, terminated, truncated, info, status, periods)."""
    env.record_periods = True
    obs, _ = env.reset(seed=seed, options=options)
    rows, done = [], False
    while not done:
        action = policy(obs)
        new, reward, terminated, truncated, info = env.step(action)
        rows.append((obs, action, new, reward, terminated, truncated, info, env.controller.status, list(env.periods)))
        obs, done = new, terminated or truncated
    return rows


def after_contact(action):
    """A policy that plays zero until its observation shows the contact, then ``action``."""
    return lambda obs: np.asarray(action, np.float32) if obs[V1_INDEX["contact"]] > 0.5 else ZERO


WALL = {**NOMINAL_OPTIONS, "obstacle_kind": "wall", "contact_phase": 0.3}


def test_v1_observation_holds_the_v0_entries_and_the_response_and_checks_clean():
    env = gym.make(ENV_ID_V1)
    assert env.observation_space.shape == (len(V1.observation.entries),) == (27,)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert {"is_success", "is_safe", "demand", "perturbation"} <= set(info)
    assert set(info["perturbation"]) == set(PERTURBATION_KEYS)
    env.close()


def test_a_zero_action_is_the_analytic_controller_whatever_the_residual_scope():
    runs = [episode(v1_env(task=V1.replace(residual_scope=scope)), WALL) for scope in ("contact", "every_decision")]
    assert [m for row in runs[0] for m, _, _ in row[8]] == [m for row in runs[1] for m, _, _ in row[8]]


@pytest.mark.parametrize("scope", ["contact", "every_decision"])
def test_a_policy_that_acts_only_after_contact_changes_the_push_and_the_plan_only_in_v1(scope):
    base = episode(v1_env(task=V1.replace(residual_scope=scope)), WALL)
    acted = episode(v1_env(task=V1.replace(residual_scope=scope)), WALL, after_contact([0.8, -0.6]))
    first = next(i for i, row in enumerate(acted) if row[0][V1_INDEX["contact"]] > 0.5)
    status = acted[first][7]
    push = [np.mean([m.push_force_true_n for row in run[first: first + 3] for m, _, _ in row[8]]) for run in (base, acted)]
    if scope == "contact":
        # v0's rule: the k_arm scale is fixed at contact, before the policy saw the contact.
        assert status.k_arm_used_n_m == base[first][7].k_arm_used_n_m
        assert push[1] == pytest.approx(push[0], rel=1e-6)
    else:
        assert status.k_arm_used_n_m == pytest.approx(2.0 ** float(np.float32(0.8)) * status.k_arm_n_m, rel=1e-12)
        assert push[1] > 1.3 * push[0] > 0
        # The contact step's swing foot was sent elsewhere: its plan changed after the contact update.
        assert status.plan_l_stop_used_m != base[first][7].plan_l_stop_used_m


def test_the_contact_steps_foothold_follows_a_shift_chosen_after_contact():
    """A wall touched early in a step: the foothold of the step in progress moves by the shift."""
    envs = v1_env(), v1_env()
    base, shifted = (episode(env, WALL, policy) for env, policy in zip(envs, (lambda obs: ZERO, after_contact([0.0, 0.5]))))
    contact = next(i for i, row in enumerate(base) if row[7].contact)
    step = base[contact][7].step_index
    landings = []
    for run in (base, shifted):
        assert any(row[7].step_index == step + 1 for row in run), "the robot must take the stopping step"
        landings.append(run[contact + 2][7].plan_l_stop_used_m - run[contact + 2][7].plan_l_stop_m)
    assert landings[0] == pytest.approx(0.0, abs=1e-12)
    shift = float(np.float32(0.5)) * 0.05
    assert landings[1] == pytest.approx(shift, abs=1e-12)
    # Where the swing foot landed: the re-plan starts from the plan's COG and the spring's measured
    # anchor (eq. 20's x_c), 1-2 mm from the plan's, so eq. 29 gives a few mm less than at contact.
    feet = [env.simulation.plan.steps[step].landing_x for env in envs]
    assert feet[1] - feet[0] == pytest.approx(shift, abs=0.005)


def test_a_light_sliding_box_is_walked_on_to_the_time_limit_and_that_is_the_success():
    box = {**NOMINAL_OPTIONS, "obstacle_kind": "sliding", "obstacle_mass_kg": 1.0, "friction": 0.1, "contact_phase": 0.5}
    rows = episode(v1_env(), box)
    *_, reward, terminated, truncated, info, status, _ = rows[-1]
    assert len(rows) == 80 and truncated and not terminated
    assert info["demand"] == "walk_on" and info["outcome"] == "pushed_through" and info["is_success"] and info["is_safe"]
    assert status.steps_since_contact >= 2 and info["travel_since_contact_m"] >= 0.2
    assert reward >= 10.0 - 1.0  # the success reward comes on the judging step
    # The same walk-on is judged by v0's rules 3 steps after contact, and ends there.
    v0 = episode(LipmPushEnv(reset_noise_scale=0.0), {k: box[k] for k in ("obstacle_kind", "obstacle_mass_kg", "friction", "contact_phase")})
    assert v0[-1][6]["outcome"] == "pushed_through" and len(v0) < 80


def test_stopping_in_front_of_a_box_that_had_to_be_pushed_is_a_safe_stall():
    # The arm spring at four times eq. 20's k stops the robot before the light box is seen to move.
    box = {**NOMINAL_OPTIONS, "obstacle_kind": "sliding", "obstacle_mass_kg": 3.0, "friction": 0.3, "contact_phase": 0.9}
    rows = episode(v1_env(k_arm_scale_max=4.0), box, lambda obs: np.array([1.0, 1.0], np.float32))
    info = rows[-1][6]
    assert info["demand"] == "walk_on"
    assert info["outcome"] == "stalled" and not info["is_success"] and info["is_safe"]


@pytest.mark.parametrize("stiffness, phase", [(3000.0, 0.2), (3000.0, 0.8)])
def test_a_board_deflects_and_holds_the_push(stiffness, phase):
    options = {**NOMINAL_OPTIONS, "obstacle_kind": "board", "stiffness_n_m": stiffness, "contact_phase": phase}
    env = v1_env()
    rows = episode(env, options)
    info = rows[-1][6]
    assert info["demand"] == "stop" and info["outcome"] == "stopped" and info["is_success"]
    deflection = info["obstacle_x_m"] - env.obstacle.x_m
    assert deflection > 0.001
    # At rest the board's spring balances the hands' push.
    assert info["push_force_true_n"] == pytest.approx(stiffness * deflection, rel=0.05)
    assert 3.0 < info["push_force_true_n"] < 15.0


def test_each_randomised_value_reaches_what_it_names():
    env = v1_env()
    model = env.model
    env.reset(seed=0, options={**NOMINAL_OPTIONS, "robot_mass_scale": 1.2, "floor_friction": 0.4, "servo_strength": 0.8})
    heavy_mass, friction, gain = float(model.body_subtreemass[env.simulation.biped.root_body]), model.geom_friction[0, 0], model.actuator_gainprm[0, 0]
    env.reset(seed=0, options=NOMINAL_OPTIONS)
    assert heavy_mass == pytest.approx(1.2 * model.body_subtreemass[env.simulation.biped.root_body], rel=1e-9)
    assert friction == 0.4 and model.geom_friction[0, 0] == 1.0
    assert gain == pytest.approx(0.8 * model.actuator_gainprm[0, 0])
    # The sensing: a bias shows in the observation's force (the observer alone reads ~0 while walking).
    env.reset(seed=0, options={**NOMINAL_OPTIONS, "force_bias_n": 0.3})
    obs, *_ = env.step(ZERO)
    assert obs[V1_INDEX["push_force_est_n"]] == pytest.approx(0.3, abs=0.02)


def test_randomisation_is_seeded_and_options_pin_it():
    env = gym.make(ENV_ID_V1)
    perturbations = [env.reset(seed=s)[1]["perturbation"] for s in (4, 4, 5)]
    assert perturbations[0] == perturbations[1] != perturbations[2]
    assert env.reset(seed=4, options={"floor_friction": 0.7})[1]["perturbation"]["floor_friction"] == 0.7
    with pytest.raises(ValueError, match="control_delay_s must be a whole number of control periods"):
        env.reset(seed=0, options={"control_delay_s": 0.01})
    with pytest.raises(ValueError, match="servo_strength must be > 0"):
        env.reset(seed=0, options={"servo_strength": 0.0})
    env.close()


def test_the_response_observation_tracks_the_hand_after_contact():
    box = {**NOMINAL_OPTIONS, "obstacle_kind": "sliding", "obstacle_mass_kg": 1.0, "friction": 0.1, "contact_phase": 0.5}
    rows = episode(v1_env(), box)
    before = [row[2] for row in rows if row[2][V1_INDEX["contact"]] < 0.5]
    after = [row[2] for row in rows if row[2][V1_INDEX["contact"]] > 0.5]
    assert all(o[V1_INDEX["hand_travel_m"]] == 0.0 for o in before)
    assert after[-1][V1_INDEX["hand_travel_m"]] > 0.2  # the box moved ahead of the hand
    assert np.mean([o[V1_INDEX["hand_speed_m_s"]] for o in after[-20:]]) > 0.02


def test_direct_actions_set_k_arm_and_l_stop_over_their_documented_ranges():
    from lipm_push_env.envs.actions import ActionParams, DirectActions

    params, direct = ActionParams(), DirectActions()
    (k_low, k_high), (l_low, l_high) = params.direct_k_arm_range_n_m, params.direct_l_stop_range_m
    low, high = (direct.residual([a, a], params) for a in (-1.0, 1.0))
    assert (low.k_arm_n_m, low.l_stop_m, high.k_arm_n_m, high.l_stop_m) == pytest.approx((k_low, l_low, k_high, l_high))
    assert low.direct and not Residual().direct
    middle = direct.residual([0.0, 0.0], params)
    assert middle.k_arm_n_m == pytest.approx((k_low * k_high) ** 0.5) and middle.l_stop_m == pytest.approx(0.5 * (l_low + l_high))
    with pytest.raises(ValueError, match="action_mode must be one of"):
        LipmPushEnv(action_mode="absolute")


def test_a_direct_policy_replaces_the_analytic_spring_and_step():
    env = v1_env(action_mode="direct")
    rows = episode(env, WALL, after_contact([-0.1, -0.5]))
    first = next(i for i, row in enumerate(rows) if row[0][V1_INDEX["contact"]] > 0.5)
    status = rows[first][7]
    params = env.action_params
    (k_low, k_high), (l_low, l_high) = params.direct_k_arm_range_n_m, params.direct_l_stop_range_m
    a0, a1 = float(np.float32(-0.1)), float(np.float32(-0.5))
    assert status.k_arm_used_n_m == pytest.approx((k_low * k_high) ** 0.5 * (k_high / k_low) ** (0.5 * a0), rel=1e-12)
    assert status.k_arm_used_n_m != status.k_arm_n_m  # the analytic k_arm is still reported beside it
    # The step in progress was re-planned with the agent's l_stop, not eq. 29's.
    assert status.plan_l_stop_used_m == pytest.approx(0.5 * (l_low + l_high) + 0.5 * a1 * (l_high - l_low), abs=1e-12)
    assert status.plan_l_stop_m != status.plan_l_stop_used_m


def test_the_episode_function_runs_v1_baselines_and_named_constants():
    from lipm_push_env.experiments.episodes import run_episode
    from lipm_push_env.envs.scenarios import Scenario

    scenario = Scenario("wall", contact_phase=0.3)
    analytic = run_episode("analytic", scenario, 5, False, env_id=ENV_ID_V1)
    again = run_episode("analytic", scenario, 5, False, env_id=ENV_ID_V1)
    assert analytic == again and analytic.demand == "stop" and analytic.is_safe
    played = run_episode("grid-1", scenario, 5, False, env_id=ENV_ID_V1, constants={"grid-1": (0.0, 0.0)})
    assert played.outcome == analytic.outcome and played.episode_steps == analytic.episode_steps
    with pytest.raises(ValueError, match="policy_name must be one of"):
        run_episode("grid-2", scenario, 5, False, env_id=ENV_ID_V1, constants={"grid-1": (0.0, 0.0)})
    with pytest.raises(ValueError, match="a constant action must be 2 numbers in \\[-1, 1\\]"):
        run_episode("bad", scenario, 5, False, env_id=ENV_ID_V1, constants={"bad": (2.0, 0.0)})
    with pytest.raises(ValueError, match="env_id must be one of"):
        run_episode("analytic", scenario, 5, False, env_id="LipmPush-v9")


def test_kind_constants_play_the_scenarios_kind_and_from_contact_waits_for_the_contact():
    from lipm_push_env.experiments.episodes import run_episode
    from lipm_push_env.envs.registration import make
    from lipm_push_env.envs.scenarios import Scenario

    board = Scenario("board", contact_phase=0.4, stiffness_n_m=1500.0)
    soft, stiff = (-0.5, 0.25), (0.25, 0.0)
    oracle = {"oracle": {"board": soft, "wall": stiff}}
    told = run_episode("oracle", board, 7, False, env_id=ENV_ID_V1, kind_constants=oracle)
    played = run_episode("soft", board, 7, False, env_id=ENV_ID_V1, constants={"soft": soft})
    assert (told.outcome, told.episode_steps, told.episode_return) == (played.outcome, played.episode_steps, played.episode_return)
    with pytest.raises(ValueError, match="has no action for obstacle kind 'board'"):
        run_episode("oracle", board, 7, False, env_id=ENV_ID_V1, kind_constants={"oracle": {"wall": stiff}})

    # From the contact on: the zero action until an observation shows the contact, by hand.
    reacting = run_episode("soft", board, 7, False, env_id=ENV_ID_V1, constants={"soft": soft}, from_contact=("soft",))
    env = make(ENV_ID_V1)
    obs, info = env.reset(seed=7, options=board.as_options())
    contact = [e.name for e in V1.observation.entries].index("contact")
    total, steps, done, zeros_before_contact = 0.0, 0, False, 0
    while not done:
        touching = obs[contact] > 0.5
        zeros_before_contact += not touching
        obs, reward, terminated, truncated, info = env.step(np.array(soft if touching else (0.0, 0.0), dtype=np.float32))
        total, steps, done = total + float(reward), steps + 1, terminated or truncated
    assert zeros_before_contact > 5 and (reacting.outcome, reacting.episode_steps) == (info["outcome"], steps)
    assert reacting.episode_return == pytest.approx(total, abs=1e-12)
    # Played from the start, the action already holds at the contact update: another episode.
    assert (reacting.episode_steps, reacting.episode_return) != (played.episode_steps, played.episode_return)


def test_a_residual_that_jitters_around_zero_does_not_upset_the_stop():
    """Every new action re-plans what is in progress: 1% jitter at every step must leave the
    analytic controller's stops as they are (re-planning a decided stop made the robot fall)."""
    rng = np.random.default_rng(0)
    for seed, kind in enumerate(("wall", "board", "wall", "board")):
        options = {**NOMINAL_OPTIONS, "obstacle_kind": kind, "stiffness_n_m": 3000.0, "contact_phase": 0.2 + 0.2 * seed}
        calm = episode(v1_env(), options)
        jitter = episode(v1_env(), options, lambda obs: rng.normal(0.0, 0.01, 2).astype(np.float32))
        assert calm[-1][6]["outcome"] == "stopped"
        assert jitter[-1][6]["outcome"] == "stopped" and jitter[-1][6]["is_safe"]
        assert abs(jitter[-1][6]["gap_m"] - calm[-1][6]["gap_m"]) < 0.01


def _unseeded_run(monkeypatch, block_updates: int) -> tuple[list, float]:
    """Observations of a seeded episode, then three unseeded ones (some ending early), each cut
    short or not, and the generator's next number: with the sensing's noise drawn ``block_updates``
    updates at a time."""
    from lipm_push_env.sim import randomize

    monkeypatch.setattr(randomize.Sensing, "BLOCK_UPDATES", block_updates)
    env = gym.make(ENV_ID_V1)
    observations = [env.reset(seed=11)[0]]
    for episode in range(4):
        for step in range(7 + 9 * episode):  # episodes cut at different points of a block
            obs, _, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
            observations.append(obs)
            if terminated or truncated:
                break
        if episode < 3:
            observations.append(env.reset()[0])
    following = float(env.unwrapped.np_random.random())
    env.close()
    return observations, following


def test_noise_drawn_in_blocks_leaves_the_generator_as_one_draw_per_update_would(monkeypatch):
    """The sensing draws its noise ahead; unseeded resets and a reader of np_random see the
    generator where one draw per control update would have left it."""
    one_by_one, following = _unseeded_run(monkeypatch, 1)
    blocks, following_blocks = _unseeded_run(monkeypatch, 50)
    assert len(one_by_one) == len(blocks)
    assert all(np.array_equal(a, b) for a, b in zip(one_by_one, blocks))
    assert following == following_blocks
