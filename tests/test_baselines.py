"""v2's fixed-rule baselines: the grid over any action size, the per-class best constants, the
Optuna search (tiny, resumable), the shipped files and the policies built from them."""

from __future__ import annotations

import json

import pytest

from lipm_push_env import cli
from lipm_push_env.envs.registration import ENV_ID_V1, ENV_ID_V2
from lipm_push_env.envs.scenarios import Scenario
from lipm_push_env.experiments import baselines, tuning
from lipm_push_env.experiments.constant import action_size, best_constant, grid_actions
from lipm_push_env.experiments.episodes import run_episode
from lipm_push_env.experiments.results import EpisodeResult


def test_the_grid_covers_the_action_box_of_any_size():
    grid = grid_actions(3, 4)
    assert len(grid) == 81 and grid["grid-0"] == (-1.0,) * 4 and grid["grid-40"] == (0.0,) * 4
    assert grid_actions(3) == {name: action for name, action in grid_actions(3, 2).items()}
    assert (action_size("LipmPush-v0"), action_size(ENV_ID_V1), action_size(ENV_ID_V2)) == (2, 2, 4)
    with pytest.raises(ValueError, match="size must be an integer >= 1"):
        grid_actions(3, 0)


def test_each_kind_and_demand_class_gets_its_own_best_constant():
    actions = {"zero": (0.0, 0.0), "defer": (0.0, 1.0)}
    results = []
    for name, won in (("zero", {("viscous", "walk_on")}), ("defer", {("viscous", "stop"), ("board", "stop")})):
        for kind, demand in (("viscous", "walk_on"), ("viscous", "stop"), ("board", "stop")):
            results.append(EpisodeResult.for_episode(
                name, Scenario(obstacle_kind=kind), 0, outcome="stopped" if (kind, demand) in won else "collided",
                is_success=(kind, demand) in won, demand=demand, episode_return=0.0, episode_steps=1, sim_time_s=0.1,
                final_gap_m=0.05, max_push_force_n=1.0, min_zmp_margin_m=0.05,
            ))
    found = best_constant(results, actions)
    assert {name: row["name"] for name, row in found["by_class"].items()} == {
        "viscous/walk_on": "zero", "viscous/stop": "defer", "board/stop": "defer",
    }


def test_a_baseline_without_its_file_names_the_command_that_makes_it(monkeypatch, tmp_path):
    monkeypatch.setitem(baselines.SHIPPED, "tuned", {ENV_ID_V2: "policies/no-such-file.json"})
    assert not baselines.is_shipped("tuned", ENV_ID_V2)
    with pytest.raises(ValueError, match="lipm-push tune --baseline tuned --env-id LipmPush-v2 --ship"):
        baselines.shipped("tuned", ENV_ID_V2)
    with pytest.raises(ValueError, match="no oracle baseline is shipped for LipmPush-v1"):
        baselines.shipped_path("oracle", ENV_ID_V1)
    with pytest.raises(ValueError, match="a constant action must be 4 numbers in"):
        baselines.constant_policy([0.0, 0.0], 4)


def _ship(monkeypatch, tmp_path, baseline: str, contents: dict) -> None:
    path = tmp_path / f"{baseline}.json"
    path.write_text(json.dumps(contents), encoding="utf-8")
    monkeypatch.setattr(baselines, "shipped_path", lambda name, env_id, _real=baselines.shipped_path: path if name == baseline else _real(name, env_id))


def test_tuned_plays_its_controller_settings_and_its_constant(monkeypatch, tmp_path):
    _ship(monkeypatch, tmp_path, "tuned", {"action": [0.0, 0.0, 0.0, 0.0], "push": {"obstacle_motion_threshold_m": 0.04}})
    kwargs = baselines.tuned_env_kwargs(ENV_ID_V2, {})
    assert kwargs["push"]["obstacle_motion_threshold_m"] == 0.04 and kwargs["push"]["tare"] is True  # on top of v2's
    scenario = Scenario("board", stiffness_n_m=500.0, contact_phase=0.5)
    analytic = run_episode("analytic", scenario, 3, False, env_id=ENV_ID_V2)
    tuned = run_episode("tuned", scenario, 3, False, env_id=ENV_ID_V2)
    deferred = run_episode("d", scenario, 3, False, env_id=ENV_ID_V2, env_kwargs=kwargs, constants={"d": (0.0,) * 4})
    assert tuned.replace(policy="d") == deferred and tuned.outcome != analytic.outcome


def test_the_oracle_plays_its_class_constant(monkeypatch, tmp_path):
    _ship(monkeypatch, tmp_path, "oracle", {"by_class": {"board/stop": {"action": [0.0, 0.0, 1.0, 0.0]}}})
    scenario = Scenario("board", stiffness_n_m=500.0, contact_phase=0.5)
    oracle = run_episode("oracle", scenario, 3, False, env_id=ENV_ID_V2)
    played = run_episode("defer", scenario, 3, False, env_id=ENV_ID_V2, constants={"defer": (0.0, 0.0, 1.0, 0.0)})
    assert oracle.replace(policy="defer") == played
    with pytest.raises(ValueError, match="the oracle has no action for obstacle class 'wall/stop' nor kind 'wall'"):
        run_episode("oracle", Scenario("wall"), 3, False, env_id=ENV_ID_V2)


def test_the_oracle_plays_the_kind_s_best_for_a_class_it_has_not_seen(monkeypatch, tmp_path):
    _ship(monkeypatch, tmp_path, "oracle", {"by_class": {}, "by_kind": {"board": {"action": [0.0, 0.0, 1.0, 0.0]}}})
    scenario = Scenario("board", stiffness_n_m=500.0, contact_phase=0.5)
    oracle = run_episode("oracle", scenario, 3, False, env_id=ENV_ID_V2)
    played = run_episode("defer", scenario, 3, False, env_id=ENV_ID_V2, constants={"defer": (0.0, 0.0, 1.0, 0.0)})
    assert oracle.replace(policy="defer") == played


def test_the_search_starts_from_the_registered_controller_and_resumes(tmp_path, capsys):
    out = tmp_path / "tune"
    found = tuning.search(ENV_ID_V2, "tuned", 2, 4, out, workers=1, progress=False)
    assert len(found["trials"]) == 2 and found["trials"][0]["params"]["obstacle_motion_threshold_m"] == 0.005
    assert found["registered"]["successes"] == found["trials"][0]["successes"]
    assert set(found["push"]) == set(tuning.TUNED_PUSH) and found["action"][2:] == [0.0, 0.0]
    again = tuning.search(ENV_ID_V2, "tuned", 3, 4, out, workers=1, progress=False)  # one more trial, the two kept
    assert [t["params"] for t in again["trials"][:2]] == [t["params"] for t in found["trials"]] and len(again["trials"]) == 3
    constant = tuning.search(ENV_ID_V2, "constant", 2, 4, tmp_path / "c", workers=1, progress=False, start_from=[0.0, 0.0, 1.0, 0.0])
    assert [t["params"] for t in constant["trials"]] == [{f"a{i}": 0.0 for i in range(4)}, {"a0": 0.0, "a1": 0.0, "a2": 1.0, "a3": 0.0}]
    assert constant["push"] == {} and len(constant["action"]) == 4
    with pytest.raises(ValueError, match="baseline must be one of"):
        tuning.search(ENV_ID_V2, "magic", 2, 4, tmp_path / "x")
    with pytest.raises(SystemExit, match="trials must be an integer >= 1"):
        cli.main(["tune", "--baseline", "constant", "--trials", "0", "--out-dir", str(tmp_path / "y")])


def _identify_episode(scenario, seed=3):
    """One v2 episode of the identify policy, the policy kept for its decisions."""
    import gymnasium as gym

    env = gym.make(ENV_ID_V2)
    obs, _ = env.reset(seed=seed, options=scenario.as_options())
    policy = baselines.IdentifyPolicy(env)
    done, info = False, {}
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
    env.close()
    return policy, info


def test_identify_gives_way_to_a_light_box_and_holds_before_a_wall():
    light, info = _identify_episode(Scenario("sliding", obstacle_mass_kg=1.0, friction=0.3, contact_phase=0.5))
    assert light.decisions and light.decisions[-1].action == "give_way", [d.reason for d in light.decisions[-3:]]
    assert light.decisions[-1].kind == "sliding" and info["is_success"]
    wall, info = _identify_episode(Scenario("wall", contact_phase=0.5))
    assert wall.decisions and all(d.action != "give_way" for d in wall.decisions)
    assert info["is_success"]


def test_identify_judges_at_the_episode_s_commanded_speed_though_it_is_made_before_the_reset(monkeypatch):
    import gymnasium as gym

    speeds = []
    decide = baselines.ObstacleIdentifier.decision
    monkeypatch.setattr(
        baselines.ObstacleIdentifier, "decision",
        lambda self, noise, f_max, speed: speeds.append(speed) or decide(self, noise, f_max, speed),
    )
    env = gym.make(ENV_ID_V2, gait_command_ranges={})
    policy = baselines.IdentifyPolicy(env)  # as run_episode makes it: before the reset
    options = {**Scenario("viscous", damping_n_s_m=40.0, contact_phase=0.5).as_options(), "stride_m": 0.14, "step_period_s": 0.7}
    obs, _ = env.reset(seed=3, options=options)
    done = False
    while not done and not speeds:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        done = terminated or truncated
    env.close()
    assert speeds and speeds[0] == pytest.approx(0.14 / 0.7)


def test_identify_plays_the_v2_episode_function_and_refuses_v1():
    scenario = Scenario("sliding", obstacle_mass_kg=1.0, friction=0.3, contact_phase=0.5)
    played = run_episode("identify", scenario, 3, False, env_id=ENV_ID_V2)
    _, info = _identify_episode(scenario)
    assert played.is_success == info["is_success"]
    import gymnasium as gym

    with pytest.raises(ValueError, match="the identify policy needs v2's observation and action"):
        baselines.IdentifyPolicy(gym.make(ENV_ID_V1))


def test_a_tuned_search_starts_from_a_constant_played_as_the_controller_s_settings():
    action = [0.2, -0.1, 1.0, 0.5]  # give-way threshold x8, contact threshold x2
    settings = tuning.start_settings(ENV_ID_V2, "tuned", action)
    push = {name: settings[name] for name in tuning.TUNED_PUSH}
    registered = tuning.registered_settings(ENV_ID_V2, "tuned", 4)
    assert push["obstacle_motion_threshold_m"] == 8 * registered["obstacle_motion_threshold_m"]
    assert push["contact_threshold_n"] == 2 * registered["contact_threshold_n"]
    scenario = Scenario("sliding", obstacle_mass_kg=4.0, friction=0.3, contact_phase=0.3)
    constant = run_episode("c", scenario, 5, False, env_id=ENV_ID_V2, constants={"c": action})
    kwargs = {"push": {**_registered_push(), **push}}
    played = run_episode("c", scenario, 5, False, env_id=ENV_ID_V2, env_kwargs=kwargs, constants={"c": [0.2, -0.1, 0.0, 0.0]})
    # The same episode; only the reward's action cost differs (the constant's threshold entries are not 0).
    assert played.replace(episode_return=0.0) == constant.replace(episode_return=0.0)
    with pytest.raises(ValueError, match="the start action must have 4 entries"):
        tuning.start_settings(ENV_ID_V2, "tuned", [0.0, 0.0])


def _registered_push():
    import gymnasium as gym

    return dict(gym.spec(ENV_ID_V2).kwargs["push"])


def test_a_search_under_env_kwargs_plays_them_and_is_not_shipped(tmp_path):
    found = tuning.search(ENV_ID_V2, "constant", 1, 4, tmp_path / "t", workers=1, progress=False, env_kwargs={"time_limit_steps": 12})
    registered = tuning.search(ENV_ID_V2, "constant", 1, 4, tmp_path / "r", workers=1, progress=False)
    assert found["env_kwargs"] == {"time_limit_steps": 12} and registered["env_kwargs"] == {}
    assert found["registered"]["successes"] == 0 < registered["registered"]["successes"]  # 1.2 s: nobody gets past or stops in time
    with pytest.raises(SystemExit, match="a search under --env-kwarg cannot be shipped"):
        cli.main(["tune", "--baseline", "constant", "--trials", "1", "--episodes", "4", "--out-dir", str(tmp_path / "s"),
                  "--env-kwarg", "time_limit_steps=12", "--ship"])


def test_an_action_file_is_read_or_refused_by_name(tmp_path):
    good = tmp_path / "tune.json"
    good.write_text(json.dumps({"action": [0, 0.5, 1, 0]}), encoding="utf-8")
    assert baselines.action_file(good, "--constant") == [0.0, 0.5, 1.0, 0.0]
    (tmp_path / "none.json").write_text(json.dumps({"best": {}}), encoding="utf-8")
    with pytest.raises(ValueError, match="--start-from .*none.json holds no action"):
        baselines.action_file(tmp_path / "none.json", "--start-from")
    with pytest.raises(ValueError, match="--constant .*missing.json"):
        baselines.action_file(tmp_path / "missing.json", "--constant")
    with pytest.raises(SystemExit, match="--start-from .*missing.json"):
        cli.main(["tune", "--baseline", "constant", "--trials", "1", "--episodes", "4", "--out-dir", str(tmp_path / "t"),
                  "--start-from", str(tmp_path / "missing.json")])


def test_the_privileged_policy_gives_way_at_once_only_where_the_obstacle_must_be_walked_on():
    """Told the demand (privileged), it plays v2's smallest give-way threshold (0.6 mm) where the
    obstacle must be walked on and the largest where it must be stopped for or is a person; the
    other entries stay the controller's; it refuses an action of other than four entries."""
    from lipm_push_env.envs.registration import ENV_ID_V3, make

    env = make(ENV_ID_V3)
    policy = baselines.privileged_policy(env)  # made before the reset, as the evaluation makes it
    unwrapped = env.unwrapped
    seen = {}
    for options in ({"obstacle_kind": "viscous", "damping_n_s_m": 10.0}, {"obstacle_kind": "wall"},
                    {"obstacle_kind": "person", "obstacle_params": {"behaviour": "hold"}}):
        obs, _ = env.reset(seed=3, options=options)
        action = policy(obs)
        seen[unwrapped.demand] = action
        assert action.shape == (4,) and action[0] == action[1] == action[3] == 0.0
        threshold = unwrapped.push.obstacle_motion_threshold_m * unwrapped.action_params.give_way_scale_max ** float(action[2])
        if unwrapped.demand == "walk_on":
            assert threshold == pytest.approx(baselines.PRIVILEGED_GIVE_WAY_M, rel=1e-6)
        else:
            assert action[2] == 1.0
    assert set(seen) == {"walk_on", "stop", "yield"}
    with pytest.raises(ValueError, match="4 entries"):
        baselines.privileged_policy(make(ENV_ID_V1))


def test_identify_excite_swings_k_arm_until_its_first_decision_then_plays_identify():
    """On v3, after the contact and before the identification decides, the k_arm entry follows
    +-0.3 sin(2 pi t / 0.6 s) of the time since contact; from the first decision on it is 0; an
    amplitude outside [0, 1] is a ValueError."""
    import math

    import numpy as np

    from lipm_push_env.control.identification import UNDECIDED
    from lipm_push_env.envs.registration import ENV_ID_V3, make

    env = make(ENV_ID_V3)
    policy = baselines.identify_excite_policy(env)
    obs, _ = env.reset(seed=4, options={"obstacle_kind": "viscous", "damping_n_s_m": 40.0, "stride_m": 0.1, "step_period_s": 1.0})
    unwrapped, swung, after = env.unwrapped, [], []
    for _ in range(80):
        action = policy(obs)
        undecided = not policy.decisions or all(d.action == UNDECIDED for d in policy.decisions)
        if policy.decisions and undecided:
            expected = baselines.EXCITE_K_ARM * math.sin(2 * math.pi * unwrapped.time_since_contact_s / baselines.EXCITE_PERIOD_S)
            assert action[0] == pytest.approx(expected, abs=1e-6)
            swung.append(action[0])
        elif policy.decisions:
            after.append(action[0])
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert swung and max(np.abs(swung)) > 0.1 and after and set(after) == {0.0}
    with pytest.raises(ValueError, match="excite_k_arm"):
        baselines.IdentifyPolicy(env, excite_k_arm=1.5)
