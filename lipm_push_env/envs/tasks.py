"""The task versions as data: each registered version's observation, action mapping, outcome
rules, obstacle demand and reward, one :class:`TaskSpec` each.

:class:`~lipm_push_env.envs.env.LipmPushEnv` takes a spec at construction (``task="v1"``, a name
of :data:`TASKS`, or a :class:`TaskSpec`) and its step calls the spec's parts; nothing in the step
asks which version it is. A new version is a new spec (with new parts where it differs) and a
registration (:mod:`lipm_push_env.envs.registration`) of the kwargs it sets beside it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

from lipm_push_env.control.controller import RESIDUAL_SCOPES

from . import outcomes
from .actions import (
    ACTION_MODES,
    ActionMapping,
    DecisionActions,
    DirectActions,
    DirectDecisionActions,
    ResidualActions,
)
from .observations import (
    BaseObservation,
    CommandObservation,
    DecisionObservation,
    ObservationSet,
    ResponseObservation,
)
from .rewards import LateRewardTerms, reward_terms


@dataclasses.dataclass(frozen=True)
class TaskSpec:
    """One task version.

    Attributes:
        name: the version's short name ("v0", "v1").
        observation: the observation's class (an instance serves one env).
        actions: each ``action_mode`` (:data:`~lipm_push_env.envs.actions.ACTION_MODES`) -> its mapping.
        rules: the outcome and success rules.
        residual_scope: where the controller reads the residual
            (:data:`~lipm_push_env.control.controller.RESIDUAL_SCOPES`).
        demand: what an obstacle demands of the robot, from its physics:
            ``demand(scenario, f_max_n, give_way_fraction, walking_speed_m_s)``
            (:func:`~lipm_push_env.envs.outcomes.scenario_requirement`,
            :func:`~lipm_push_env.envs.outcomes.physical_requirement`).
        reward: the reward's terms of one step (:func:`~lipm_push_env.envs.rewards.reward_terms`'s signature).
    """

    name: str
    observation: type[ObservationSet]
    actions: Mapping[str, ActionMapping]
    rules: outcomes.OutcomeRules
    residual_scope: str
    demand: Callable[..., str] = outcomes.scenario_requirement
    reward: Callable[..., dict] = reward_terms

    def __post_init__(self) -> None:
        if self.residual_scope not in RESIDUAL_SCOPES:
            raise ValueError(f"TaskSpec.residual_scope must be one of {RESIDUAL_SCOPES}, got {self.residual_scope!r}")
        if set(self.actions) != set(ACTION_MODES):
            raise ValueError(f"TaskSpec.actions must map each of {ACTION_MODES}, got {sorted(self.actions)}")

    def replace(self, **changes) -> TaskSpec:
        """A copy with some parts changed (an ablation, or a test's mix of versions)."""
        return dataclasses.replace(self, **changes)


_ACTIONS = {"residual": ResidualActions(), "direct": DirectActions()}

V0 = TaskSpec(
    name="v0", observation=BaseObservation, actions=_ACTIONS, rules=outcomes.ContactRules(), residual_scope="contact",
)
"""``LipmPush-v0`` (frozen): the residual read at the contact's decision, any stop or walk-on a
success, the 22-entry observation of the robot as measured."""

V1 = TaskSpec(
    name="v1", observation=ResponseObservation, actions=_ACTIONS, rules=outcomes.TaskRules(),
    residual_scope="every_decision",
)
"""``LipmPush-v1``: the residual at every decision, success as the task demands it, the estimates
as sensed and the obstacle's response in the observation (27 entries)."""

V2 = TaskSpec(
    name="v2", observation=DecisionObservation, actions={"residual": DecisionActions(), "direct": DirectDecisionActions()},
    rules=outcomes.ResumableTaskRules(), residual_scope="every_decision", demand=outcomes.physical_requirement,
)
"""``LipmPush-v2``: v1's residual and two more entries that scale the controller's decisions (the
give-way and contact thresholds), the thresholds and the tared force in the observation (31
entries), every obstacle's demand from its resistance at the walking speed, and rules under which
a robot that stopped may still walk on."""

V3_BUDGET = V2.replace(name="v3-budget", rules=outcomes.BudgetRules(), reward=LateRewardTerms())
"""v3's first building block, not registered (the budget probe's): v2 with a time budget to get past an
obstacle that gives way (:class:`~lipm_push_env.envs.outcomes.BudgetRules`) and the late penalty
in its reward (:class:`~lipm_push_env.envs.rewards.LateRewardTerms`). Play it with
``task=V3_BUDGET`` beside v2's registered kwargs."""

V3 = V2.replace(
    name="v3", observation=CommandObservation, rules=outcomes.BudgetRules(), reward=LateRewardTerms(),
    demand=outcomes.world_requirement,
)
"""``LipmPush-v3``: v2's actions and decisions, the gait command in the observation (33 entries),
a time budget to get past an obstacle that gives way
(:class:`~lipm_push_env.envs.outcomes.BudgetRules`, the late outcome) and the late penalty in the
reward (:class:`~lipm_push_env.envs.rewards.LateRewardTerms`). The obstacle units' demands are
their kinds' rules (:mod:`lipm_push_env.envs.obstacle_demands`), v2's kinds v2's."""

TASKS = {spec.name: spec for spec in (V0, V1, V2, V3)}
"""Each task version's name -> its spec."""


def task_spec(task: str | TaskSpec) -> TaskSpec:
    """The spec of ``task``: a name of :data:`TASKS` or a spec itself."""
    if isinstance(task, TaskSpec):
        return task
    if not isinstance(task, str) or task not in TASKS:
        raise ValueError(f"task must be one of {tuple(TASKS)} or a TaskSpec, got {task!r}")
    return TASKS[task]
