"""Scenario sampling and pinning: validation, the sampling distributions, the reset-options semantics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import stats

from lipm_push_env.envs.scenarios import ScenarioRanges
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS, SCENARIO_KEYS, UNIT_KINDS, Scenario, pin_scenario, sample_scenario
from lipm_push_env.sim.obstacles import KINDS

G = 9.81
F_MAX_N = 15.0


def test_kinds_and_keys_are_the_issues_names():
    assert OBSTACLE_KINDS == ("wall", "sliding", "viscous", "board", "door", "person", "sticking_box", "padded_wall")
    assert UNIT_KINDS == tuple(KINDS)  # the units' registry, named without MuJoCo in the envs' light module
    assert SCENARIO_KEYS == ("obstacle_kind", "obstacle_mass_kg", "friction", "damping_n_s_m", "contact_phase", "stiffness_n_m")


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"obstacle_kind": "none"}, "obstacle_kind"),
        ({"obstacle_mass_kg": 0.0}, "obstacle_mass_kg"),
        ({"friction": -0.1}, "friction"),
        ({"damping_n_s_m": -1.0}, "damping_n_s_m"),
        ({"contact_phase": 1.01}, "contact_phase"),
        ({"contact_phase": float("nan")}, "contact_phase"),
    ],
)
def test_scenario_rejects_unphysical_values_naming_the_field(changes, field):
    with pytest.raises(ValueError, match=f"Scenario.{field}"):
        Scenario(**changes)


def test_scenario_is_frozen_and_its_options_rebuild_it():
    scenario = Scenario("viscous", 3.0, 0.1, 40.0, 0.25)
    with pytest.raises(dataclasses.FrozenInstanceError):
        scenario.friction = 0.2
    assert Scenario(**scenario.as_options()) == scenario
    assert list(scenario.as_options()) == list(SCENARIO_KEYS)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"mass_range_kg": (5.0, 2.0)}, "mass_range_kg must have low <= high"),
        ({"friction_range": (-0.1, 0.3)}, "friction_range must be >= 0"),
        ({"damping_range_n_s_m": (-5.0, 3.0)}, "damping_range_n_s_m must be >= 0"),
        ({"contact_phase_range": (0.2, 1.5)}, "contact_phase_range must be <= 1"),
        ({"mass_range_kg": (0.0, 2.0)}, "mass_range_kg must be > 0"),
        ({"mass_range_kg": [1.0, 2.0]}, r"mass_range_kg must be a \(low, high\) tuple"),
        ({"friction_range": (0.1, 0.2, 0.3)}, r"friction_range must be a \(low, high\) tuple"),
        ({"sliding_weight": -1.0}, "sliding_weight must be >= 0"),
        ({"wall_weight": 0.0, "sliding_weight": 0.0, "viscous_weight": 0.0}, "at least one"),
    ],
)
def test_ranges_reject_inverted_unsigned_or_malformed_bounds(changes, message):
    with pytest.raises(ValueError, match=message):
        ScenarioRanges(**changes)


def test_default_ranges_hold_boxes_that_move_and_boxes_that_hold_under_the_arms_push():
    ranges = ScenarioRanges()
    (m_lo, m_hi), (mu_lo, mu_hi) = ranges.mass_range_kg, ranges.friction_range
    assert mu_lo * m_lo * G < F_MAX_N < mu_hi * m_hi * G
    assert ranges.contact_phase_range == (0.0, 1.0)


def test_sampling_is_deterministic_for_a_seed():
    ranges = ScenarioRanges()
    first = [sample_scenario(np.random.default_rng(7), ranges) for _ in range(3)]
    again = [sample_scenario(np.random.default_rng(7), ranges) for _ in range(3)]
    assert first == again
    assert sample_scenario(np.random.default_rng(8), ranges) != first[0]


def test_sampled_kinds_follow_the_weights_and_numbers_fill_their_ranges_uniformly():
    ranges = ScenarioRanges(wall_weight=1.0, sliding_weight=3.0, viscous_weight=0.0, mass_range_kg=(2.0, 30.0))
    rng = np.random.default_rng(0)
    draws = [sample_scenario(rng, ranges) for _ in range(4000)]
    counts = [sum(s.obstacle_kind == kind for s in draws) for kind in OBSTACLE_KINDS]
    assert counts[2] == 0
    assert stats.chisquare(counts[:2], [1000, 3000]).pvalue > 1e-3
    for key, (low, high) in (
        ("obstacle_mass_kg", ranges.mass_range_kg),
        ("friction", ranges.friction_range),
        ("damping_n_s_m", ranges.damping_range_n_s_m),
        ("contact_phase", ranges.contact_phase_range),
    ):
        values = np.array([getattr(s, key) for s in draws])
        assert low <= values.min() and values.max() <= high
        assert stats.kstest(values, stats.uniform(low, high - low).cdf).pvalue > 1e-3, key


def test_a_degenerate_range_pins_the_value():
    ranges = ScenarioRanges(friction_range=(0.2, 0.2))
    assert sample_scenario(np.random.default_rng(1), ranges).friction == 0.2


def test_sampling_rejects_a_legacy_random_state_and_a_wrong_ranges_type():
    with pytest.raises(ValueError, match="numpy.random.Generator"):
        sample_scenario(np.random.RandomState(0), ScenarioRanges())
    with pytest.raises(ValueError, match="ScenarioRanges"):
        sample_scenario(np.random.default_rng(0), {"mass_range_kg": (1, 2)})


def test_pinning_replaces_only_the_given_keys():
    base = Scenario("wall", 5.0, 0.3, 20.0, 0.5)
    pinned = pin_scenario(base, {"obstacle_kind": "sliding", "friction": np.float32(0.125), "contact_phase": 1})
    assert pinned == Scenario("sliding", 5.0, 0.125, 20.0, 1.0)
    assert isinstance(pinned.friction, float)
    assert pin_scenario(base, None) is base
    assert pin_scenario(base, {}) == base


@pytest.mark.parametrize(
    ("options", "named"),
    [
        ({"mass": 3.0}, ["'mass'", "obstacle_mass_kg"]),
        ({"obstacle_kind": "none"}, ["obstacle_kind", "'none'", "wall", "sliding", "viscous"]),
        ({"obstacle_mass_kg": -2.0}, ["obstacle_mass_kg", "> 0", "-2.0"]),
        ({"contact_phase": 1.5}, ["contact_phase", "<= 1", "1.5"]),
        ({"friction": "0.3"}, ["friction", "number", "'0.3'"]),
        ({"damping_n_s_m": True}, ["damping_n_s_m", "number", "True"]),
    ],
)
def test_pinning_rejects_unknown_keys_and_bad_values_naming_key_value_and_range(options, named):
    with pytest.raises(ValueError) as error:
        pin_scenario(Scenario(), options)
    for text in named:
        assert text in str(error.value)


def test_pinning_rejects_options_that_are_not_a_mapping():
    with pytest.raises(ValueError, match="mapping"):
        pin_scenario(Scenario(), [("friction", 0.1)])


def test_the_new_kinds_at_zero_weight_leave_every_older_draw_as_it_was():
    """The kind is drawn by inverse CDF: zero weights after v2's four leave their intervals, so a
    generator gives v0-v2 the kinds it gave them before the new kinds existed."""
    for weights in ((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.0, 1.0), (0.0, 2.0, 1.0, 1.0)):
        ranges = ScenarioRanges(**dict(zip(("wall_weight", "sliding_weight", "viscous_weight", "board_weight"), weights)))
        new, old = np.random.default_rng(3), np.random.default_rng(3)
        p = np.array(weights) / sum(weights)
        for _ in range(300):
            drawn = sample_scenario(new, ranges)
            kind = ("wall", "sliding", "viscous", "board")[int(old.choice(4, p=p))]
            numbers = [old.uniform(*r) for r in (ranges.mass_range_kg, ranges.friction_range, ranges.damping_range_n_s_m, ranges.contact_phase_range)]
            if ranges.board_weight > 0:
                numbers.append(old.uniform(*ranges.stiffness_range_n_m))
            assert drawn.obstacle_kind == kind and drawn.obstacle_mass_kg == numbers[0] and drawn.contact_phase == numbers[3]
    both = ScenarioRanges(door_weight=1.0, person_weight=3.0, wall_weight=0.0, sliding_weight=0.0, viscous_weight=0.0)
    assert both.unit_kinds == ("door", "person")
    kinds = [sample_scenario(np.random.default_rng(i), both).obstacle_kind for i in range(400)]
    assert set(kinds) == {"door", "person"} and 200 < kinds.count("person") < 400
