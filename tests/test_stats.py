"""The evaluation's statistics: Wilson intervals against their definition, counts against loops, the verdict."""

from __future__ import annotations

import math

import pytest
from scipy import optimize, stats
from synthetic_episodes import plain_result, synthetic_episode

from lipm_push_env.experiments import stats as st
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, make_scenario_set
from lipm_push_env.envs.scenarios import ScenarioRanges
from lipm_push_env.experiments.stats import (
    Binning,
    Rate,
    breakdown,
    heatmap_counts,
    outcome_counts,
    success_rates,
    verdict,
    wilson_interval,
)

POLICIES = ["analytic", "residual"]


def _wilson_by_root_finding(successes, n, z=1.959963984540054):
    """The Wilson interval as its definition: the p with |phat - p| = z sqrt(p (1 - p) / n)."""
    phat = successes / n

    def gap(p):
        return (phat - p) ** 2 - z * z * p * (1 - p) / n

    # at 0/n and n/n one end is the observed rate itself, a root that bracketing must step past
    low = 0.0 if successes == 0 else optimize.brentq(gap, 0.0, min(phat, 1 - 1e-12), xtol=1e-14)
    high = 1.0 if successes == n else optimize.brentq(gap, max(phat, 1e-12), 1.0, xtol=1e-14)
    return low, high


@pytest.mark.parametrize(("successes", "n"), [(0, 10), (10, 10), (5, 10), (1, 3), (37, 120), (119, 120), (0, 1)])
def test_wilson_interval_matches_its_definition(successes, n):
    assert wilson_interval(successes, n) == pytest.approx(_wilson_by_root_finding(successes, n), abs=1e-10)


def test_wilson_interval_holds_the_observed_rate_exactly():
    """Rounding must not put the rate outside its interval (300/300 once gave an upper bound of
    1 - 1e-16, and the report's error bars refused the negative length)."""
    for n in range(1, 601):
        for successes in {0, 1, n // 2, n - 1, n}:
            low, high = wilson_interval(successes, n)
            assert low <= successes / n <= high
        assert wilson_interval(n, n)[1] == 1.0 and wilson_interval(0, n)[0] == 0.0


def test_wilson_interval_known_values():
    z2 = stats.norm.ppf(0.975) ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0))
    assert wilson_interval(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    low, high = wilson_interval(5, 10, confidence=0.99)
    assert low < 0.236593 and high > 0.763407


@pytest.mark.parametrize(("successes", "n", "confidence"), [(1, 0, 0.95), (-1, 5, 0.95), (6, 5, 0.95), (1.5, 5, 0.95), (1, 5, 1.0)])
def test_wilson_interval_rejects_bad_counts(successes, n, confidence):
    with pytest.raises(ValueError):
        wilson_interval(successes, n, confidence)


def test_breakdowns_and_heatmap_count_what_a_loop_counts():
    results = [synthetic_episode(p, s, EVAL_SEED_BASE + i, False) for i, s in enumerate(make_scenario_set(ScenarioRanges(), 60, 4)) for p in POLICIES]
    binning = Binning.from_ranges(ScenarioRanges(), bins=3)
    phases = breakdown(results, "phase", binning)
    for policy in POLICIES:
        for b, label in enumerate(st.strata("phase", binning)):
            mine = [r for r in results if r.policy == policy and b / 3 <= r.contact_phase < (b + 1) / 3]
            assert phases[policy][label] == Rate(sum(r.is_success for r in mine), len(mine))
    successes, episodes = heatmap_counts(results, "analytic", "kind", "phase", binning)
    assert episodes.sum() == 60 and episodes[0].sum() == 20 and successes.sum() == success_rates(results)["analytic"].successes
    kinds = breakdown(results, "kind")
    assert "board" not in kinds["residual"]  # the synthetic set has no board: no stratum, not 0/0
    assert sum(rate.n for kind, rate in kinds["residual"].items() if kind != "board") == 60
    counts = outcome_counts(results)
    assert counts["analytic"]["stopped"] == success_rates(results)["analytic"].successes
    assert sum(counts["analytic"].values()) == 60


def test_binning_puts_values_beyond_the_edges_in_the_end_bins_and_rejects_bad_edges():
    binning = Binning((1.0, 5.0, 10.0), (0.0, 1.0), (0.0, 0.5, 1.0))
    assert st.stratum_index(plain_result(obstacle_mass_kg=50.0), "mass", binning) == 1
    assert st.stratum_index(plain_result(obstacle_mass_kg=0.5), "mass", binning) == 0
    assert st.stratum_index(plain_result(contact_phase=0.5), "phase", binning) == 1
    assert st.strata("mass", binning) == ["1-5 kg", "5-10 kg"]
    with pytest.raises(ValueError, match="mass_edges_kg"):
        Binning((1.0, 1.0), (0.0, 1.0), (0.0, 1.0))
    with pytest.raises(ValueError, match="needs a Binning"):
        st.strata("mass")


def test_verdict_states_the_target_from_the_counts():
    def results(policy, wins_by_kind, n=20):
        return [plain_result(policy, i < wins, obstacle_kind=kind) for kind, wins in wins_by_kind.items() for i in range(n)]

    base = results("analytic", {"wall": 10, "sliding": 8, "viscous": 9})
    good = verdict(base + results("residual", {"wall": 19, "sliding": 18, "viscous": 20}))
    assert good.higher and good.above and not good.overlap and good.worse_kinds == [] and good.met
    assert good.candidate_rate == Rate(57, 60) and good.by_kind["wall"] == (Rate(19, 20), Rate(10, 20))
    close = verdict(base + results("residual", {"wall": 12, "sliding": 10, "viscous": 9}))
    assert close.higher and close.overlap and not close.above and not close.met
    uneven = verdict(base + results("residual", {"wall": 20, "sliding": 20, "viscous": 8}))
    assert uneven.above and uneven.worse_kinds == ["viscous"] and not uneven.met
    lower = verdict(results("analytic", {"wall": 20, "sliding": 20, "viscous": 20}) + results("residual", {"wall": 2, "sliding": 1, "viscous": 0}))
    assert not lower.higher and not lower.overlap and not lower.above and not lower.met
    assert verdict(base) is None


def test_rate_prints_rate_interval_and_counts():
    low, high = wilson_interval(3, 4)
    assert str(Rate(3, 4)) == f"75.0% [{low:.1%}, {high:.1%}] (3/4)"
    assert math.isclose(Rate(3, 4).rate, 0.75)
