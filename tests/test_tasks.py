"""Task versions as data: each version is a TaskSpec, chosen at construction; a new one needs no branch in the env."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lipm_push_env.envs.actions import ActionEntry, ResidualActions
from lipm_push_env.envs.env import LipmPushEnv
from lipm_push_env.envs.observations import BaseObservation, ObservationEntry
from lipm_push_env.envs.registration import V1_KWARGS, VERSIONS
from lipm_push_env.envs.tasks import TASKS, V0, V1, TaskSpec, task_spec

WALL = {"obstacle_kind": "wall", "contact_phase": 0.5}


def test_each_version_is_a_spec_of_its_parts():
    assert task_spec("v0") is V0 and task_spec(V1) is V1 and set(TASKS) >= {"v0", "v1"}
    assert (V0.residual_scope, V0.rules.name, len(V0.observation.entries)) == ("contact", "contact", 22)
    assert (V1.residual_scope, V1.rules.name, len(V1.observation.entries)) == ("every_decision", "task", 27)
    assert V1.observation.entries[:22] == V0.observation.entries
    assert LipmPushEnv().task is V0 and LipmPushEnv(**V1_KWARGS).task is V1
    assert all(kwargs.get("task", "v0") in TASKS for kwargs in VERSIONS.values())


@pytest.mark.parametrize("bad", ["v9", 1, None, ["v1"]])
def test_an_unknown_task_is_a_value_error_that_names_the_choices(bad):
    with pytest.raises(ValueError, match=r"task must be one of \('v0', 'v1'"):
        LipmPushEnv(task=bad)


def test_a_spec_checks_its_parts():
    with pytest.raises(ValueError, match="TaskSpec.residual_scope must be one of"):
        V1.replace(residual_scope="sometimes")
    with pytest.raises(ValueError, match=r"TaskSpec.actions must map each of \('residual', 'direct'\)"):
        V1.replace(actions={"residual": ResidualActions()})


class _WithHandHeight(BaseObservation):
    """v0's observation and one more entry: the hand's height, a new version's observation would add."""

    entries = (*BaseObservation.entries, ObservationEntry("hand_z_again_m", -1.0, 1.0, "arm tip z in the pelvis frame [m]"))

    def values(self, env, measurement, status, zmp_margin_m):
        return [*super().values(env, measurement, status, zmp_margin_m), measurement.hand_z_base_m]


class _ThreeEntries(ResidualActions):
    entries = (*ResidualActions.entries, ActionEntry("unused", "an entry the mapping ignores"))

    def residual(self, action, params):
        return ResidualActions().residual(self.checked(action)[:2], params)


def test_a_new_version_is_a_new_spec_and_the_env_takes_it_as_it_is():
    spec = V0.replace(name="v0-plus", observation=_WithHandHeight, actions={"residual": _ThreeEntries(), "direct": V0.actions["direct"]})
    env, base = LipmPushEnv(task=spec), LipmPushEnv()
    assert env.observation_space.shape == (23,) and env.action_space.shape == (3,)
    obs, _ = env.reset(seed=3, options=WALL)
    ref, _ = base.reset(seed=3, options=WALL)
    for _ in range(15):
        obs, reward, *_ = env.step(np.array([0.3, -0.2, 0.9], np.float32))
        ref, ref_reward, *_ = base.step(np.array([0.3, -0.2], np.float32))
        assert np.array_equal(obs[:22], ref) and obs[22] == obs[10] and env.observation_space.contains(obs)
    with pytest.raises(ValueError, match=r"action must have shape \(3,\) \(k_arm_scale, l_stop_shift, unused\)"):
        env.step(np.zeros(2, np.float32))


def test_an_env_with_a_spec_pickles():
    env = LipmPushEnv(task=V1.replace(residual_scope="contact"))
    copy = pickle.loads(pickle.dumps(env))
    assert copy.task == env.task and copy.task.residual_scope == "contact"
    assert isinstance(copy.task, TaskSpec)
