"""The report: its counts against the episodes run, valid HTML, readable tables, the verdict, the figures."""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from matplotlib import image

from lipm_push_env.experiments import evaluation as ev
from lipm_push_env.experiments import evaluation_cli
from lipm_push_env.core import lipm
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, make_scenario_set
from lipm_push_env.envs.scenarios import ScenarioRanges
from lipm_push_env.envs.registration import VERSIONS
from lipm_push_env.experiments import plotting
from lipm_push_env.experiments.report import NOT_FIXED_RULES, best_fixed_rule, paired_counts, success_definition, write_report
from lipm_push_env.envs.outcomes import OUTCOMES
from lipm_push_env.experiments.results import EpisodeResult
from lipm_push_env.envs.scenarios import Scenario
from lipm_push_env.experiments.stats import Binning, Rate

Z_B_M, MASS_KG, STEP_S, STRIDE_M, F_MAX_N, REACH_M = 0.55, 35.6, 1.0, 0.1, 15.0, 0.1
SOLE_HALF_M = 0.135


def pushing_episode(policy: str, scenario: Scenario, seed: int, record_trajectory: bool) -> EpisodeResult:
    """One LIPM step into an obstacle touched at the scenario's phase, then the arm's spring (eqs. 11-12, 22-24).

    "no_arm" pushes with no spring; "residual" with a spring half again as stiff as "analytic"'s.
    Success is that the COG turns back before its front surface reaches the obstacle.
    """
    w = math.sqrt(9.81 / Z_B_M)
    x0 = -STRIDE_M / 2
    v0 = w * STRIDE_M / 2 * (1 + math.cosh(w * STEP_S)) / math.sinh(w * STEP_S)
    t_c = scenario.contact_phase * STEP_S
    x_c, v_c = (float(a) for a in lipm.lipm_state(x0, v0, t_c, Z_B_M))
    k = {"no_arm": 0.0, "analytic": 1.0, "residual": 1.5}[policy] * F_MAX_N / REACH_M
    t = np.linspace(0.0, t_c + 1.5, 151)
    before = t < t_c
    x = np.empty_like(t)
    v = np.empty_like(t)
    x[before], v[before] = lipm.lipm_state(x0, v0, t[before], Z_B_M)
    x[~before], v[~before] = lipm.push_state(x_c, v_c, t[~before] - t_c, Z_B_M, k, MASS_KG)
    force = np.where(before, 0.0, k * (x - x_c))
    success = bool(np.all(x < x_c + REACH_M))
    ankle = 0.3
    trajectory = {
        "t_s": t,
        "cog_x_m": x,
        "cog_v_m_s": v,
        "base_x_m": ankle + x,
        "obstacle_x_m": np.full_like(t, ankle + x_c + REACH_M + 0.2),
        "push_force_true_n": force,
        "push_force_est_n": force + 0.8 + 0.3 * np.sin(7 * t),
        "hand_x_base_m": 0.3 - np.where(before, 0.0, x - x_c),
        "hand_z_base_m": np.full_like(t, -0.1),
        "zmp_x_m": ankle + 0.02 * np.sin(3 * t),
        "support_min_m": np.full_like(t, ankle - SOLE_HALF_M),
        "support_max_m": np.full_like(t, ankle + SOLE_HALF_M),
        "orbital_energy": np.where(
            before, lipm.orbital_energy(x, v, Z_B_M), lipm.push_orbital_energy(x, v, x_c, Z_B_M, k, MASS_KG)
        ),
        "contact_time_s": t_c,
        "cog_height_m": Z_B_M,
        "arm_stiffness_n_m": k,
        "robot_mass_kg": MASS_KG,
        "contact_cog_x_m": x_c,
    }
    outcome = "stopped" if success else "collided"
    return EpisodeResult.for_episode(
        policy, scenario, seed, outcome=outcome, is_success=success,
        episode_return=float(-np.abs(x - x_c).sum()),
        episode_steps=len(t),
        sim_time_s=float(t[-1]),
        final_gap_m=float(x_c + REACH_M - x[-1]),
        max_push_force_n=float(max(force.max(), 0.0)),
        min_zmp_margin_m=SOLE_HALF_M - 0.02,
        trajectory=trajectory if record_trajectory else None,
    )


class _TagChecker(HTMLParser):
    """Collects the tags and image sources of a page and whether every element closes in order."""

    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.seen, self.images, self.errors = [], [], [], []

    def handle_starttag(self, tag, attrs):
        self.seen.append(tag)
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(tag)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """`run` of the command-line helpers on 9 scenarios and three policies, as `lipm-push eval` will do."""
    out = tmp_path_factory.mktemp("eval")
    parser = argparse.ArgumentParser()
    evaluation_cli.add_arguments(parser)
    args = parser.parse_args(["--out-dir", str(out), "--episodes", "9", "--workers", "1", "--no-progress", "--examples", "2"])
    assert evaluation_cli.run(args, pushing_episode) == 0
    return out, ev.load_results(out)


def test_a_tiny_evaluation_writes_a_report_whose_counts_equal_the_episodes_run(tiny_run):
    out, results = tiny_run
    assert len(results) == 27
    rows = list(csv.DictReader(open(out / "episodes.csv", newline="")))
    assert len(rows) == 27 and len(json.loads((out / "episodes.json").read_text())) == 27
    markdown = (out / "report.md").read_text()
    for policy in ev.DEFAULT_POLICIES:
        mine = [r for r in rows if r["policy"] == policy]
        successes = sum(r["is_success"] == "True" for r in mine)
        assert re.search(rf"^\| {policy} \| {successes} \| 9 \| ", markdown, re.M), policy
        outcomes = [sum(r["outcome"] == o for r in mine) for o in OUTCOMES]
        assert f"| {policy} | " + " | ".join(map(str, outcomes)) + " | 9 |" in markdown
    assert "27 episodes: 3 policies (analytic, residual, no_arm) on 9 scenarios" in markdown
    assert f"reset seeds {EVAL_SEED_BASE}-{EVAL_SEED_BASE + 8}" in markdown


def test_the_csv_holds_every_field_of_every_episode(tiny_run):
    out, results = tiny_run
    rows = list(csv.DictReader(open(out / "episodes.csv", newline="")))
    for row, result in zip(rows, results):
        assert row["policy"] == result.policy and int(row["scenario_id"]) == result.scenario_id
        assert float(row["obstacle_mass_kg"]) == result.obstacle_mass_kg
        assert float(row["final_gap_m"]) == result.final_gap_m
        assert row["outcome"] == result.outcome


def test_the_html_page_is_well_formed_and_its_images_exist(tiny_run):
    out, _ = tiny_run
    page = (out / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    checker = _TagChecker()
    checker.feed(page)
    checker.close()
    assert checker.errors == [] and checker.stack == []
    assert {"html", "head", "title", "body", "table", "h1", "h2", "img"} <= set(checker.seen)
    assert len(checker.images) == 6
    for src in checker.images:
        assert not src.startswith("/") and (out / src).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    markdown_images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", (out / "report.md").read_text())
    assert markdown_images == checker.images


def test_example_figures_hold_a_panel_per_available_series_group(tmp_path, tiny_run):
    _, results = tiny_run
    examples = [r for r in results if r.trajectory is not None]
    assert {r.scenario_id for r in examples} == {0, 1}
    full = write_report(examples, tmp_path / "full")
    figure = next(p for p in full.figures if p.name == "example_000000.png")
    assert image.imread(figure).shape[0] == pytest.approx(3 * 3.4 * 110, abs=2)

    keep = {"t_s", "base_x_m", "contact_time_s"}
    sparse = [r.replace(trajectory={k: v for k, v in r.trajectory.items() if k in keep}) for r in examples]
    small = write_report(sparse, tmp_path / "sparse")
    figure = next(p for p in small.figures if p.name == "example_000000.png")
    assert image.imread(figure).shape[0] == pytest.approx(3.4 * 110, abs=2)

    bare = [r.replace(trajectory={"t_s": r.trajectory["t_s"]}) for r in examples]
    none = write_report(bare, tmp_path / "bare")
    assert not any(p.name.startswith("example") for p in none.figures)
    assert "hold none of the plotted series" in none.markdown.read_text()


def _results(policy, wins_by_phase, n=10):
    """n episodes per contact phase, the first ``wins`` of them successes."""
    scenarios = make_scenario_set(ScenarioRanges(), 3, seed=0)
    made = []
    for phase, wins in wins_by_phase.items():
        for i in range(n):
            scenario = Scenario(scenarios[i % 3].obstacle_kind, 5.0, 0.3, 20.0, phase)
            made.append(
                EpisodeResult.for_episode(
                    policy, scenario, EVAL_SEED_BASE + i, outcome="stopped" if i < wins else "fell", is_success=i < wins,
                    episode_return=0.0, episode_steps=1, sim_time_s=1.0, final_gap_m=0.1, max_push_force_n=1.0,
                    min_zmp_margin_m=0.01,
                ).replace(scenario_id=i)
            )
    return made


@pytest.mark.parametrize("n_policies", [1, 3, 6])
def test_heatmaps_are_a_grid_of_panels_about_as_tall_as_wide(tmp_path, monkeypatch, n_policies):
    """One panel per policy, two abreast: six policies in one row were a 2882 x 418 strip whose
    cells could not be read at a page's width."""
    figures = {}
    save = plotting.save

    def keep(fig, path, dpi):
        figures[path.name] = fig
        return save(fig, path, dpi)

    monkeypatch.setattr(plotting, "save", keep)
    policies = [f"policy{i}" for i in range(n_policies)]
    files = write_report([r for policy in policies for r in _results(policy, {0.1: 9, 0.5: 6, 0.9: 1})], tmp_path)
    for name in ("heatmap_mass_friction.png", "heatmap_kind_phase.png"):
        height, width, _ = image.imread(next(p for p in files.figures if p.name == name)).shape
        assert 0.5 < width / height < 3, (name, width, height)
        panels = [ax for ax in figures[name].axes if ax.get_title()]
        assert [ax.get_title() for ax in panels] == policies
        assert len({ax.get_position().x0 for ax in panels}) == min(2, n_policies)  # two columns at most


def test_the_verdict_and_the_failures_are_stated_with_their_numbers(tmp_path):
    results = _results("analytic", {0.1: 9, 0.5: 6, 0.9: 1}) + _results("residual", {0.1: 10, 0.5: 10, 0.9: 9})
    binning = Binning((1.0, 10.0), (0.0, 1.0), (0.0, 1 / 3, 2 / 3, 1.0))
    text = write_report(results, tmp_path, binning=binning).markdown.read_text()
    assert f"residual: {Rate(29, 30)}; analytic: {Rate(16, 30)}" in text
    assert "the 95% intervals do not overlap" in text
    assert "not worse than analytic in any obstacle kind" in text and "Target met." in text
    assert f"lowest success at contact phase 0.667-1: {Rate(1, 10)}" in text
    assert "analytic: 14 failures in 30 episodes; their outcomes: fell 14." in text
    assert f"| 0.667-1 | {Rate(1, 10)} | {Rate(9, 10)} |" in text

    close = _results("analytic", {0.1: 9, 0.5: 8, 0.9: 6}) + _results("residual", {0.1: 9, 0.5: 9, 0.9: 7})
    text = write_report(close, tmp_path / "close", binning=binning).markdown.read_text()
    assert "Target not met: the intervals overlap." in text

    worse = _results("analytic", {0.1: 10, 0.5: 10, 0.9: 10}) + _results("residual", {0.1: 1, 0.5: 0, 0.9: 0})
    text = write_report(worse, tmp_path / "worse", binning=binning).markdown.read_text()
    assert "rate is not higher than analytic's, and the 95% intervals do not overlap." in text
    assert "Target not met: its rate is not higher; it is worse in wall, sliding, viscous." in text

    alone = write_report(_results("no_arm", {0.5: 10}), tmp_path / "alone").markdown.read_text()
    assert "No verdict" in alone and "no_arm: no failure in 10 episodes." in alone


def test_breakdown_cells_show_a_dash_where_a_policy_met_no_such_obstacle(tmp_path):
    results = _results("analytic", {0.5: 5}, n=3)
    walls = [r for r in results if r.obstacle_kind == "wall"]
    text = write_report(walls + _results("constant", {0.5: 5}, n=3), tmp_path).markdown.read_text()
    assert "| sliding | - |" in text and f"| wall | {Rate(1, 1)} |" in text
    # A kind no policy met is no row (v3's kinds in a v2 report).
    alone = write_report(walls, tmp_path / "walls").markdown.read_text()
    assert "| sliding |" not in alone and "| door |" not in alone and f"| wall | {Rate(1, 1)} |" in alone


def test_a_report_needs_episodes(tmp_path):
    with pytest.raises(ValueError, match="non-empty"):
        write_report([], tmp_path)


def test_the_verdict_sets_the_candidate_against_the_best_fixed_rule_on_the_same_scenarios(tmp_path):
    results = (
        _results("analytic", {0.5: 5}) + _results("constant", {0.5: 9}) + _results("oracle", {0.5: 10})
        + _results("residual", {0.5: 8})
    )
    assert best_fixed_rule(results, "residual") == "constant"  # the oracle is told the class: not a fixed rule
    assert paired_counts(results, "residual", "constant") == (0, 1, 10)
    text = write_report(results, tmp_path).markdown.read_text()
    assert "## Verdict: residual against analytic" in text
    assert "## Verdict: residual against the best fixed rule, constant" in text
    assert "On the 10 scenarios both ran, residual wins 3 and loses 0 (exact sign test p = 0.25)." in text
    assert "On the 10 scenarios both ran, residual wins 0 and loses 1 (exact sign test p = 1)." in text


def test_a_report_without_a_learned_policy_says_so_and_not_that_analytic_is_missing(tmp_path):
    text = write_report(_results("analytic", {0.5: 5}) + _results("constant", {0.5: 9}), tmp_path).markdown.read_text()
    assert "No verdict: the results hold no episode of 'residual' (no learned policy was evaluated" in text
    assert "of 'analytic'" not in text and text.count("## Verdict") == 1


def test_the_learned_policies_are_not_fixed_rules():
    from lipm_push_env.experiments.episodes import GIVEN_MODELS, LEARNED

    assert set(LEARNED) | set(GIVEN_MODELS) <= NOT_FIXED_RULES


def test_the_header_says_what_success_means_on_each_registered_version():
    definitions = {env_id: success_definition(env_id) for env_id in VERSIONS}
    assert len(set(definitions.values())) == len(VERSIONS)
    assert "whatever the obstacle" in definitions["LipmPush-v0"]
    assert "may still walk on" in definitions["LipmPush-v2"] and "at the walking speed" in definitions["LipmPush-v2"]
    assert success_definition(None).startswith("Success is the environment's is_success")
