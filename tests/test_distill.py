"""The privileged teacher and its DAgger student (lipm_push_env.experiments.distill): the privileged
entries are the episode's own, the wrapped env passes both checkers, the teacher plays a plain env
as it played the wrapped one, and the student learns a teacher whose action it can tell."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from lipm_push_env.envs.outcomes import REQUIREMENTS
from lipm_push_env.envs.registration import ENV_ID_V3
from lipm_push_env.envs.scenarios import SCENARIO_KINDS
from lipm_push_env.experiments.distill import DistillConfig, PrivilegedObservation, distill, privileged_features, teacher_policy
from lipm_push_env.experiments.episodes import run_episode, shipped_policy_dir
from lipm_push_env.experiments.evaluation import make_scenario_set
from lipm_push_env.experiments.models import RUN_FILE
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATHS, load_config
from lipm_push_env.experiments.training import load_policy, train


@pytest.fixture(scope="module")
def teacher_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("teacher")
    train(load_config(DEFAULT_CONFIG_PATHS["ppo"], ENV_ID_V3), out, 0, quick=True, progress=False, wrapper=PrivilegedObservation)
    return out


def test_the_privileged_entries_are_the_episode_s_kind_demand_and_reaction_time():
    env = PrivilegedObservation(gym.make(ENV_ID_V3))
    for kind in ("person", "viscous"):
        obs, info = env.reset(seed=7, options={"obstacle_kind": kind})
        plain = len(obs) - len(SCENARIO_KINDS) - len(REQUIREMENTS) - 1
        kinds, demands, reaction = np.split(obs[plain:], [len(SCENARIO_KINDS), len(SCENARIO_KINDS) + len(REQUIREMENTS)])
        assert kinds.sum() == 1 and SCENARIO_KINDS[int(np.argmax(kinds))] == kind
        assert demands.sum() == 1 and REQUIREMENTS[int(np.argmax(demands))] == env.unwrapped.demand
        expected = env.unwrapped.obstacle_unit_params.reaction_time_s if kind == "person" else 0.0
        assert reaction[0] == pytest.approx(expected) and (kind != "person" or 0.2 <= expected <= 0.5)
        assert env.observation_space.contains(obs)
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        np.testing.assert_array_equal(obs[plain:], np.concatenate([kinds, demands, reaction]))  # constant over the episode


@pytest.mark.filterwarnings("ignore:.*(infinity|different from the unwrapped).*:UserWarning")  # the reaction time's open top; a wrapper
def test_the_wrapped_env_passes_gymnasium_s_and_sb3_s_checkers():
    check_env(PrivilegedObservation(gym.make(ENV_ID_V3)), skip_render_check=True)
    sb3_check_env(PrivilegedObservation(gym.make(ENV_ID_V3).unwrapped), warn=False)


def test_a_non_flat_observation_is_refused():
    class DictEnv(gym.Env):
        observation_space = gym.spaces.Dict({"a": gym.spaces.Box(-1, 1, (2,))})
        action_space = gym.spaces.Box(-1, 1, (1,))

    with pytest.raises(ValueError, match="extends a flat Box observation"):
        PrivilegedObservation(DictEnv())


def test_the_teacher_plays_the_plain_env_as_the_wrapped_one(teacher_dir):
    record = json.loads((teacher_dir / RUN_FILE).read_text(encoding="utf-8"))
    assert record["env_wrapper"] == "lipm_push_env.experiments.distill.PrivilegedObservation"
    model = load_policy(teacher_dir)
    wrapped, plain = PrivilegedObservation(gym.make(ENV_ID_V3)), gym.make(ENV_ID_V3)
    act = teacher_policy(teacher_dir, plain)
    (w_obs, _), (p_obs, _) = wrapped.reset(seed=3), plain.reset(seed=3)
    for _ in range(8):
        a = model.predict(w_obs)
        np.testing.assert_array_equal(act(p_obs), a)
        w_obs, *_ = wrapped.step(a)
        p_obs, *_ = plain.step(a)


def test_a_teacher_of_other_spaces_or_env_is_refused(teacher_dir, capsys):
    with pytest.raises(ValueError, match="with the privileged entries gives"):
        teacher_policy(shipped_policy_dir(ENV_ID_V3), gym.make(ENV_ID_V3))
    with pytest.raises(ValueError, match="was trained on LipmPush-v3, not LipmPush-v2"):
        teacher_policy(teacher_dir, gym.make("LipmPush-v2"))
    # As a residual (lipm-push eval --model-dir): named for what it is, not a shape mismatch deep in SB3.
    from lipm_push_env import cli

    assert cli.main(["eval", "--model-dir", str(teacher_dir), "--policies", "residual", "--episodes", "8", "--out-dir", str(teacher_dir / "eval")]) == 2
    assert "wrapped in lipm_push_env.experiments.distill.PrivilegedObservation: it plays only so wrapped" in capsys.readouterr().err


def test_a_resume_with_another_wrapper_is_refused(teacher_dir, tmp_path):
    config = load_config(DEFAULT_CONFIG_PATHS["ppo"], ENV_ID_V3).quick()
    with pytest.raises(ValueError, match="env wrapper lipm_push_env.experiments.distill.PrivilegedObservation, not None"):
        train(config.replace(n_timesteps=config.n_timesteps * 2), teacher_dir, 0, resume=True, progress=False)


def _constant_teacher(teacher_dir, tmp_path, action) -> str:
    """The teacher's folder with its action head set to a constant: weights 0, bias ``action``."""
    out = tmp_path / "constant-teacher"
    out.mkdir()
    model = PPO.load(teacher_dir / "model.zip", device="cpu")
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.copy_(torch.tensor(action))
    model.save(out / "model.zip")
    for name in ("vecnormalize.pkl", RUN_FILE):
        (out / name).write_bytes((teacher_dir / name).read_bytes())
    return out


def test_the_student_learns_a_teacher_it_can_tell(teacher_dir, tmp_path):
    action = [0.3, -0.2, 0.5, 0.1]
    teacher = _constant_teacher(teacher_dir, tmp_path, action)
    record = distill(teacher, tmp_path / "student", seed=1, config=DistillConfig(iterations=2, episodes_per_iteration=3, epochs=60), progress=False)
    first, last = record["rounds"]
    assert first["beta"] == 1.0 and last["beta"] == 0.5 and last["states"] > first["states"] > 0
    assert last["mse"] < 1e-3 < np.mean(np.square(action))  # from the zero head's mean square error
    student = load_policy(tmp_path / "student", gym.make(ENV_ID_V3))  # a model of the plain env
    obs, _ = gym.make(ENV_ID_V3).reset(seed=11)
    np.testing.assert_allclose(student.predict(obs), action, atol=0.05)
    with pytest.raises(ValueError, match="already holds a model"):
        distill(teacher, tmp_path / "student", progress=False)


def test_a_teacher_without_the_wrapper_is_refused(tmp_path):
    with pytest.raises(ValueError, match="has no run.json"):
        distill(tmp_path, tmp_path / "student", progress=False)
    (tmp_path / RUN_FILE).write_text(json.dumps({"config": {}}), encoding="utf-8")
    with pytest.raises(ValueError, match="was not trained with lipm_push_env.experiments.distill.PrivilegedObservation"):
        distill(tmp_path, tmp_path / "student", progress=False)


def test_the_evaluation_plays_the_teacher_and_the_student_by_name(teacher_dir, tmp_path):
    scenario = make_scenario_set(gym.make(ENV_ID_V3).unwrapped.scenario_ranges, 8, 0)[5]
    result = run_episode("teacher", scenario, 5, False, env_id=ENV_ID_V3, model_dirs={"teacher": str(teacher_dir)})
    assert result.policy == "teacher" and result.episode_steps > 0
    with pytest.raises(ValueError, match="the student policy needs a model directory"):
        run_episode("student", scenario, 5, False, env_id=ENV_ID_V3)


def test_an_episode_without_a_known_kind_or_demand_has_no_privileged_features():
    from types import SimpleNamespace

    for kind, demand in (("none", "stop"), ("wall", None)):
        with pytest.raises(ValueError, match=f"obstacle kind {kind!r} with demand {demand!r}"):
            privileged_features(SimpleNamespace(scenario=SimpleNamespace(obstacle_kind=kind), demand=demand, obstacle_unit_params=None))
