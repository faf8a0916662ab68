"""The next version's time budget to get past an obstacle that gives way (``BudgetRules``) and
its reward (``LateRewardTerms``): the rule on hand-made step facts, the budget from the commanded
speed, the reward's terms, and an episode of the analytic controller and v2's best constant."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lipm_push_env.envs import outcomes
from lipm_push_env.envs.env import LipmPushEnv
from lipm_push_env.envs.outcomes import (
    EITHER,
    LATE,
    MUST_STOP,
    MUST_WALK_ON,
    PUSHED_THROUGH,
    STOPPED,
    TIMEOUT,
    BudgetRules,
    OutcomeParams,
    StepFacts,
    pass_budget_s,
)
from lipm_push_env.envs.registration import V2_KWARGS
from lipm_push_env.envs.rewards import RewardParams, LateRewardTerms, reward_terms
from lipm_push_env.envs.tasks import TASKS, V2, V3_BUDGET

P = OutcomeParams()
RULES = BudgetRules()
BUDGET_S = 0.2 / (0.5 * 0.1) + 1.0
"""At the default gait (0.1 m in 1 s): 0.2 m at half of 0.1 m/s, and 1 s for the push's start."""
EXACT = {
    "force_bias_n": 0.0, "force_noise_std_n": 0.0, "robot_mass_scale": 1.0, "control_delay_s": 0.0,
    "com_noise_std_m": 0.0, "com_velocity_noise_std_m_s": 0.0, "floor_friction": 1.0, "servo_strength": 1.0,
}


def facts(time_s: float, travel_m: float = 0.0, steps: int = 0, demand: str = MUST_WALK_ON, rest_s: float = 0.0,
          gap_m: float = 0.05, last_step: bool = False, pushing: bool = True, contact: bool = True) -> StepFacts:
    return StepFacts(False, False, rest_s, pushing, contact, steps, travel_m, gap_m, demand, last_step, time_s, 0.1)


@pytest.mark.parametrize(
    "step, expected",
    [
        (facts(BUDGET_S, travel_m=0.2, steps=2), None),  # passed exactly at the budget: goes on, judged at the time limit
        (facts(BUDGET_S - 0.1, travel_m=0.19, steps=3), None),  # not yet, in time
        (facts(BUDGET_S, travel_m=0.19, steps=3), LATE),  # 1 cm short at the budget
        (facts(BUDGET_S, travel_m=0.5, steps=1), LATE),  # too few steps begun
        (facts(BUDGET_S + 0.1, travel_m=0.1, steps=2), LATE),  # one step late
        (facts(7.0, travel_m=0.6, steps=6, last_step=True), PUSHED_THROUGH),  # passed in budget, judged at the time limit
        (facts(3.0, travel_m=0.1, steps=2, last_step=True), TIMEOUT),  # contact late: budget beyond the time limit
        (facts(BUDGET_S + 1.0, travel_m=0.0, demand=EITHER, rest_s=0.2, pushing=False), STOPPED),  # either: a stop at any time
        (facts(BUDGET_S, travel_m=0.1, steps=2, demand=EITHER), LATE),  # either, walked on late
        (facts(7.0, travel_m=0.0, demand=MUST_STOP, rest_s=0.2, pushing=False), STOPPED),  # a stop where one is demanded
        (facts(7.0, travel_m=0.0, demand=MUST_STOP), None),  # no budget for an obstacle to be stopped at
        (facts(BUDGET_S + 1.0, travel_m=0.0, rest_s=1.0, pushing=False), LATE),  # standing in front of a walk-on
        (facts(BUDGET_S + 1.0, contact=False), None),  # no contact, no budget
        (facts(BUDGET_S + 1.0)._replace(collided=True), outcomes.COLLIDED),
    ],
)
def test_the_budget_rule(step, expected):
    assert RULES.outcome(step, P) == expected


def test_late_is_a_safe_failure_ending_the_episode_inside_the_task():
    late = facts(BUDGET_S)
    assert outcomes.is_safe(LATE) and not RULES.success(LATE, MUST_WALK_ON) and not RULES.success(LATE, EITHER)
    assert not RULES.truncated(LATE, late)  # a termination
    assert RULES.truncated(PUSHED_THROUGH, facts(7.0, 0.6, 6, last_step=True))  # judged at the time limit, as in v2
    assert RULES.success(PUSHED_THROUGH, MUST_WALK_ON) and RULES.success(STOPPED, MUST_STOP)


@pytest.mark.parametrize("stride_m, period_s, budget_s", [(0.1, 1.0, 5.0), (0.15, 0.75, 3.0)])
def test_the_budget_follows_the_commanded_speed(stride_m, period_s, budget_s):
    # 0.2 m at half the commanded speed (0.1 and 0.2 m/s), and 1 s for the push's start.
    assert pass_budget_s(0.2, stride_m / period_s, 0.5, 1.0) == pytest.approx(budget_s)
    assert pass_budget_s(0.2, stride_m / period_s, RULES.speed_fraction, RULES.allowance_s) == pytest.approx(budget_s)


@dataclasses.dataclass(frozen=True)
class RecordingRules(BudgetRules):
    seen: list = dataclasses.field(default_factory=list, compare=False)

    def outcome(self, facts, params):
        self.seen.append(facts)
        return super().outcome(facts, params)


@pytest.mark.parametrize("stride_m, period_s", [(0.1, 1.0), (0.12, 0.8)])
def test_the_env_gives_the_rules_the_episodes_commanded_speed_and_the_time_since_contact(stride_m, period_s):
    rules = RecordingRules()
    env = LipmPushEnv(**{**V2_KWARGS, "reset_noise_scale": 0.0, "task": V3_BUDGET.replace(rules=rules)})
    env.reset(seed=0, options={"obstacle_kind": "wall", "stride_m": stride_m, "step_period_s": period_s, **EXACT})
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.zeros(4, np.float32))
        done = terminated or truncated
    assert [f.walking_speed_m_s for f in rules.seen] == pytest.approx([stride_m / period_s] * len(rules.seen))
    times = [f.time_since_contact_s for f in rules.seen if f.contact]
    assert times[0] == 0.0 and np.allclose(np.diff(times), env.step_s)


def test_v0_to_v2_keep_their_rules_and_rewards():
    assert [type(TASKS[v].rules) for v in ("v0", "v1", "v2")] == [outcomes.ContactRules, outcomes.TaskRules, outcomes.ResumableTaskRules]
    assert all(TASKS[v].reward is reward_terms for v in ("v0", "v1", "v2")) and "v3-budget" not in TASKS
    assert V3_BUDGET == V2.replace(name="v3-budget", rules=BudgetRules(), reward=LateRewardTerms())


def test_the_late_reward_prices_deferral_and_lateness_below_a_collision():
    late_terms, w, zero = LateRewardTerms(), RewardParams(), np.zeros(4)
    standing = facts(2.0, pushing=False)
    terms = late_terms(None, False, 0.05, zero, 0.05, w, facts=standing)
    assert terms["reward_pending"] == -0.05 and terms["reward_late"] == 0.0
    assert {k: v for k, v in terms.items() if k not in ("reward_pending", "reward_late")} == reward_terms(None, False, 0.05, zero, 0.05, w)
    assert late_terms(None, False, 0.05, zero, 0.05, w, facts=facts(2.0))["reward_pending"] == 0.0  # walking on behind it
    assert late_terms(None, False, 0.05, zero, 0.05, w, facts=facts(2.0, demand=MUST_STOP, pushing=False))["reward_pending"] == 0.0
    assert late_terms(LATE, False, 0.05, zero, 0.05, w, facts=facts(BUDGET_S))["reward_late"] == -5.0
    # Late after pending the whole of an 80-step episode still beats a collision.
    assert late_terms.late_penalty + late_terms.pending_cost * 80 < w.collision_penalty
    with pytest.raises(ValueError, match="pending_cost"):
        LateRewardTerms(pending_cost=-1.0)


def play(action, options):
    env = LipmPushEnv(**{**V2_KWARGS, "reset_noise_scale": 0.0, "task": V3_BUDGET})
    env.reset(seed=0, options=options)
    passed_s, done, ret = None, False, 0.0
    while not done:
        _, reward, terminated, truncated, info = env.step(np.array(action, np.float32))
        ret += reward
        done = terminated or truncated
        if passed_s is None and info["travel_since_contact_m"] >= P.walk_on_travel_m:
            passed_s = env.time_since_contact_s
    return info, passed_s, ret, truncated


def test_on_a_viscous_box_the_analytic_controller_passes_early_and_the_deferring_constant_late_in_budget():
    options = {"obstacle_kind": "viscous", "damping_n_s_m": 100.0, "contact_phase": 0.6, **EXACT}
    analytic, analytic_s, analytic_return, truncated = play((0, 0, 0, 0), options)
    assert analytic["outcome"] == PUSHED_THROUGH and analytic["is_success"] and truncated
    constant, constant_s, constant_return, _ = play((0, 0, 1, 0), options)  # v2's best constant: the 40 mm give-way threshold
    assert constant["outcome"] == PUSHED_THROUGH and constant["is_success"]
    # Measured: 0.2 m past the contact 1.8 s after it, and 4.8 s after it deferred, within the 5 s budget.
    assert analytic_s == pytest.approx(1.8) and constant_s == pytest.approx(4.8) and constant_s <= BUDGET_S
    assert analytic_return - constant_return == pytest.approx(1.85, abs=0.2)  # the pending cost of the deferral


@pytest.mark.parametrize(
    "step, demand, expected, success",
    [
        (facts(7.0, rest_s=0.2, pushing=False, gap_m=0.05), outcomes.MUST_YIELD, STOPPED, True),  # at rest at the person
        (facts(7.0, rest_s=0.2, pushing=False, gap_m=0.4), outcomes.MUST_YIELD, outcomes.STALLED, True),  # short of one who stepped back
        (facts(BUDGET_S + 2.0, travel_m=0.0), outcomes.MUST_YIELD, None, False),  # no budget: never late
        (facts(7.0, travel_m=0.6, steps=6, last_step=True), outcomes.MUST_YIELD, PUSHED_THROUGH, False),  # followed: a second touch
        (facts(7.0, travel_m=0.6, steps=6, last_step=True), outcomes.REST_OR_PASS, PUSHED_THROUGH, True),  # behind a fast walker
        (facts(7.0, rest_s=0.2, pushing=False, gap_m=0.4), outcomes.REST_OR_PASS, outcomes.STALLED, True),
        (facts(7.0, rest_s=0.2, pushing=False, gap_m=0.4), MUST_STOP, outcomes.STALLED, False),  # a box's stall is no success
    ],
)
def test_a_person_is_yielded_to_at_any_distance_without_a_budget(step, demand, expected, success):
    step = step._replace(demand=demand)
    outcome = RULES.outcome(step, P)
    assert outcome == expected
    if outcome is not None:
        assert RULES.success(outcome, demand) is success
        stall = reward_terms(outcome, RULES.success(outcome, demand), 0.05, np.zeros(4), step.gap_m, RewardParams(stall_penalty=5.0))["reward_stall"]
        assert stall == (-5.0 if outcome == outcomes.STALLED and not success else 0.0)


def test_v3_judges_v2_s_kinds_as_v2_and_its_report_says_what_every_kind_demands():
    """v3's task demand is v2's rule on v2's kinds (the units have theirs), under its own sentence
    in the evaluation report's header, which names the door's and the person's demands."""
    v3 = TASKS["v3"]
    assert v3.demand is outcomes.world_requirement
    for kind, extra in (("viscous", {"damping_n_s_m": 50.0}), ("sliding", {"friction": 0.1, "obstacle_mass_kg": 5.0}), ("wall", {})):
        scenario = outcomes_scenario(kind, **extra)
        for speed in (0.05, 0.1, 0.2):
            assert v3.demand(scenario, 15.0, 0.8, speed) == outcomes.physical_requirement(scenario, 15.0, 0.8, speed)
    sentence = outcomes.DEMAND_RULES[v3.demand]
    assert "door" in sentence and "person" in sentence and "padded" in sentence


def outcomes_scenario(kind: str, **fields):
    from lipm_push_env.envs.scenarios import Scenario

    return Scenario(obstacle_kind=kind, **fields)
