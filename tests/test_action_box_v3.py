"""v3's action covers its best fixed rules: every setting of the shipped tuned controller that a
residual entry scales lies inside that entry's range, not on its edge (on v2 the tuned give-way
threshold, 50 mm, lay outside the box's 0.6-40 mm), and the best constant is not on the box's
edge in any decision entry it moved."""

from __future__ import annotations

import math

import gymnasium as gym

import lipm_push_env  # noqa: F401  (registers the envs)
from lipm_push_env.core.params import PushParams, params_from
from lipm_push_env.envs.actions import ActionParams
from lipm_push_env.envs.registration import ENV_ID_V3
from lipm_push_env.experiments import baselines, tuning

EDGE = 0.95
"""How far into the box (in action units, of 1) a setting must lie to count as inside, not on its edge."""


def registered(env_id: str) -> tuple[PushParams, ActionParams]:
    kwargs = gym.spec(env_id).kwargs
    names = {f.name for f in ActionParams.__dataclass_fields__.values()}
    return params_from(PushParams, kwargs.get("push"), "push"), ActionParams(**{k: v for k, v in kwargs.items() if k in names})


def action_units(value: float, base: float, scale_max: float) -> float:
    """Where ``value`` lies in an entry that multiplies ``base`` by ``scale_max ** a``, a in [-1, 1]."""
    return math.log(value / base) / math.log(scale_max)


def test_the_tuned_controller_s_thresholds_lie_inside_the_decision_entries():
    push, box = registered(ENV_ID_V3)
    tuned = baselines.shipped("tuned", ENV_ID_V3)
    settings = tuned["push"]
    give_way = action_units(settings["obstacle_motion_threshold_m"], push.obstacle_motion_threshold_m, box.give_way_scale_max)
    contact = action_units(settings["contact_threshold_n"], push.contact_threshold_n, box.contact_threshold_scale_max)
    assert abs(give_way) < EDGE, (settings["obstacle_motion_threshold_m"], give_way)
    assert abs(contact) < EDGE, (settings["contact_threshold_n"], contact)
    if settings["noise_sigmas"] > 0 and push.noise_sigmas > 0:  # the noise multiple is scaled by the same entry
        assert abs(action_units(settings["noise_sigmas"], push.noise_sigmas, box.contact_threshold_scale_max)) < EDGE
    # The k_arm scale and l_stop shift the tuned rule plays are the action's own entries: inside too.
    assert all(abs(a) < EDGE for a in tuned["action"][:2]), tuned["action"]


def test_the_whole_tuned_search_space_fits_inside_the_decision_entries():
    """Whatever a later search finds, the thresholds it can set are inside the box."""
    push, box = registered(ENV_ID_V3)
    for name, base, scale_max in (
        ("obstacle_motion_threshold_m", push.obstacle_motion_threshold_m, box.give_way_scale_max),
        ("contact_threshold_n", push.contact_threshold_n, box.contact_threshold_scale_max),
    ):
        _, low, high = tuning.TUNED_PUSH[name]
        assert -EDGE < action_units(low, base, scale_max) < action_units(high, base, scale_max) < EDGE, name


def test_the_best_constant_is_inside_the_box_where_it_is_not_the_controller_s_own():
    constant = baselines.shipped("constant", ENV_ID_V3)["action"]
    assert len(constant) == 4 and all(-1.0 <= a <= 1.0 for a in constant)
    # The grid's corners are the box's edges: a best constant at +-1 in an entry says the box may
    # be too small there; the give-way entry's +1 (160 mm) holds the decision past any hand travel
    # the gait makes, so it is the one edge that means "never", argued in the registration.
    assert all(abs(a) < 1.0 for i, a in enumerate(constant) if i != 2), constant
