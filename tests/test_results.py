"""EpisodeResult: numpy scalars, its JSON record, equality, and errors that name the bad field."""

from __future__ import annotations

import json

import pytest
from synthetic_episodes import plain_result, synthetic_episode

from lipm_push_env.experiments.evaluation import make_scenario_set
from lipm_push_env.envs.scenarios import ScenarioRanges
from lipm_push_env.experiments.results import EpisodeResult


@pytest.fixture(scope="module")
def scenarios():
    return make_scenario_set(ScenarioRanges(), 12, seed=5)


def test_episode_result_takes_numpy_scalars_and_round_trips_through_json(scenarios):
    result = synthetic_episode("analytic", scenarios[0], 11, False)
    assert type(result.episode_steps) is int and type(result.sim_time_s) is float
    again = EpisodeResult.from_record(json.loads(json.dumps(result.to_record())))
    assert again == result
    assert again.scenario == scenarios[0]


def test_episode_result_equality_ignores_wall_time_and_trajectory(scenarios):
    result = synthetic_episode("analytic", scenarios[0], 11, True)
    assert result.replace(wall_time_s=3.0, trajectory=None) == result
    assert result.replace(final_gap_m=0.5) != result


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"outcome": "won"}, "outcome must be one of"),
        ({"is_success": 1}, "is_success must be a bool"),
        ({"episode_steps": -1}, "episode_steps must be >= 0"),
        ({"max_push_force_n": float("inf")}, "max_push_force_n must be finite"),
        ({"policy": "../evil"}, "policy must be a name"),
        ({"obstacle_kind": "none"}, "obstacle_kind must be one of"),
        ({"contact_phase": 2.0}, "contact_phase must be <= 1"),
        ({"trajectory": {"t_s": [0.0, 1.0], "cog_x": [0.0, 1.0]}}, "unknown key"),
        ({"trajectory": {"t_s": [0.0, 1.0], "cog_x_m": [0.0]}}, r"cog_x_m.*len\(t_s\) = 2"),
        ({"trajectory": {"cog_x_m": [0.0]}}, "no t_s"),
        ({"trajectory": {"t_s": [0.0], "contact_time_s": [1.0, 2.0]}}, "contact_time_s.*scalar"),
    ],
)
def test_episode_result_rejects_bad_fields_naming_them(changes, message):
    with pytest.raises(ValueError, match=message):
        plain_result().replace(**changes)
