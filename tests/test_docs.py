"""The documentation: the site builds as ``make docs`` builds it, warnings as errors and every
reference into the package resolved (Sphinx's nitpicky mode), so a broken cross-reference in a
docstring or a page fails the suite (one build, ~25-35 s on 2 cores: autodoc imports every
module); the README's example runs and prints what it says; its headline table is the committed
evaluation's."""

from __future__ import annotations

import csv
import importlib.util
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import lipm_push_env
from lipm_push_env.envs.outcomes import is_safe
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS, V2_KINDS
from lipm_push_env.experiments import paired
from lipm_push_env.experiments.stats import wilson_interval

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
MISSING = [name for name in ("sphinx", "furo", "myst_parser") if importlib.util.find_spec(name) is None]
needs_sphinx = pytest.mark.skipif(
    bool(MISSING), reason=f"the docs need {', '.join(MISSING)}: pip install -e '.[docs]' (Python 3.11+)"
)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs")
    command = [
        sys.executable, "-m", "sphinx", "-W", "--keep-going", "-n", "-q",
        "-d", str(out / "doctrees"), str(ROOT / "docs"), str(out / "html"),
    ]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"sphinx-build -W -n failed:\n{result.stderr[-6000:]}"
    return out / "html"


@needs_sphinx
def test_the_strict_build_passes_and_every_module_has_its_api_page(site):
    modules = ["lipm_push_env"] + [m.name for m in pkgutil.walk_packages(lipm_push_env.__path__, "lipm_push_env.")]
    missing = [m for m in modules if not (site / "api" / f"{m}.html").is_file()]
    assert not missing, f"modules without an API page: {missing}"
    for page in ("index", "quickstart", "environment", "architecture", "layout", "v1", "v2", "studies", "speed", "api"):
        assert (site / f"{page}.html").is_file(), page
    assert (site / "results" / "v1-gsde" / "README.html").is_file()  # the committed results' own pages


@needs_sphinx
def test_the_env_docstring_renders_as_markdown(site):
    """LipmPushEnv's docstring stays Markdown (help()); on the site its sections are headings and
    its pipe tables tables, the ones the module fills in from the code among them."""
    from lipm_push_env.envs.env import LipmPushEnv

    assert "## Observation Space" in LipmPushEnv.__doc__
    page = (site / "api" / "lipm_push_env.envs.env.html").read_text(encoding="utf-8")
    body = page[page.index('id="lipm_push_env.envs.env.LipmPushEnv"'):]
    for section in ("Description", "Action Space", "Observation Space", "Rewards", "Episode End", "Arguments"):
        assert re.search(rf'class="rubric"[^>]*>{section}<', body), section
    assert "## " not in re.sub(r"<[^>]+>", "", body)
    assert body.count("<table") >= 3  # the action table, and the observation and argument tables built from code
    assert "cog_x_stance_m" in body and "time_limit_steps" in body


@needs_sphinx
def test_every_command_and_option_is_on_the_quick_start(site):
    from lipm_push_env import cli

    page = (site / "quickstart.html").read_text(encoding="utf-8")
    for name in cli.SUBCOMMANDS:
        assert f'id="lipm-push-{name}"' in page, name
    assert "--board-stiffness" in page and "--checkpoint-freq" in page


def _readme_example() -> tuple[str, str]:
    """The README's environment example and the output its last line's comment promises."""
    section = README[README.index("## The environment"):]
    code = section[section.index("```python\n") + len("```python\n"):section.index("\n```", section.index("```python"))]
    promised = code.strip().splitlines()[-1].partition("# ")[2]
    return code, promised


def test_the_readme_example_runs_and_prints_what_it_says():
    code, promised = _readme_example()
    assert promised, "the example's print line says what it prints"
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == promised


HEADLINE_LABELS = {
    "analytic": "analytic (the paper's controller, made robust)", "residual": "residual (shipped PPO policy)",
    "constant": "constant (the best constant action)", "tuned": "tuned (the best tuned controller)",
    "identify": "identify (online identification)", "identify_excite": "identify_excite (identification, the speed excited)",
    "oracle": "oracle (told the obstacle's class)", "privileged": "privileged (told the demand)", "no_arm": "no arm force",
}
"""The README headline table's label of each policy of ``make run``'s v3 evaluation."""


def headline_row(episodes: list[dict[str, str]], policy: str) -> str:
    """The README headline table's row of ``policy``, from the evaluation's episode rows."""
    rows = [e for e in episodes if e["policy"] == policy]
    n, wins = len(rows), sum(e["is_success"] == "True" for e in rows)
    safe = sum(is_safe(e["outcome"]) for e in rows)
    (low, high), (safe_low, safe_high) = wilson_interval(wins, n), wilson_interval(safe, n)
    of_kind = {k: [e for e in rows if e["obstacle_kind"] == k] for k in OBSTACLE_KINDS}
    by_kind = [f"{sum(e['is_success'] == 'True' for e in of_kind[k])}/{len(of_kind[k])}" for k in OBSTACLE_KINDS]
    cells = [HEADLINE_LABELS[policy], f"{100 * wins / n:.1f}% ({wins}/{n})", f"[{100 * low:.1f}%, {100 * high:.1f}%]",
             f"{100 * safe / n:.1f}%", f"[{100 * safe_low:.1f}%, {100 * safe_high:.1f}%]", *by_kind]
    return "| " + " | ".join(cells) + " |"


def test_the_readme_headline_table_is_the_committed_evaluation():
    """Each row of the README's headline table, recomputed from the committed episodes of the main
    job's v3 evaluation (every policy on the same 400 scenarios), and every policy of that
    evaluation in the table: it is what ``make run`` reports."""
    with open(ROOT / "results" / "v3-evaluation-shipped" / "episodes.csv", newline="", encoding="utf-8") as handle:
        episodes = list(csv.DictReader(handle))
    assert {e["policy"] for e in episodes} == set(HEADLINE_LABELS)
    table = README[README.index("## Headline result"):README.index("## Training")]
    for policy in HEADLINE_LABELS:
        row = headline_row(episodes, policy)
        assert row in table, (policy, row)


def test_make_run_evaluates_the_newest_version_with_a_shipped_residual_first():
    from lipm_push_env.envs.registration import VERSIONS
    from lipm_push_env.experiments.episodes import SHIPPED_POLICIES, default_policies

    newest = [env_id for env_id in VERSIONS if env_id in SHIPPED_POLICIES][-1]
    recipe = (ROOT / "Makefile").read_text(encoding="utf-8").split("\nrun:")[1].split("\n\n")[0]
    evals = re.findall(r"eval --env-id (\S+)", recipe)
    assert evals[0] == newest and "residual" in default_policies(newest)
    assert f"`lipm-push eval --env-id {newest}`" in README


def _rows(path: Path, policy: str) -> list[dict[str, str]]:
    """The policy's episodes in an episodes file (.csv or .jsonl), read as ``lipm-push paired`` reads them."""
    return list(paired.load(f"{path}:{policy}").values())


def test_the_v2_page_s_evaluation_table_is_the_committed_episodes():
    """Each row of docs/v2.md's evaluation table, recomputed from results/v2-evaluation and the
    residual and direct checks' episodes (every policy on the same 400 scenarios)."""
    page = (ROOT / "docs" / "v2.md").read_text(encoding="utf-8")
    table = page[page.index("## The evaluation set"):page.index("## Feasibility")]
    results = ROOT / "results"
    sources = {
        **{label: (results / "v2-evaluation" / "episodes.csv", policy) for label, policy in
           (("analytic", "analytic"), ("constant", "constant"), ("tuned", "tuned"), ("identify", "identify"),
            ("oracle", "oracle"), ("no arm", "no_arm"))},
        "residual (shipped)": (results / "v2-evaluation" / "episodes.csv", "residual"),
        **{f"residual, seed {s} (check)": (results / "v2-residual-check" / f"episodes-s{s}.csv", "residual") for s in (0, 1)},
        **{f"direct PPO, seed {s} (check)": (results / "v2-direct-check" / f"episodes-s{s}.jsonl", "direct") for s in (0, 1)},
    }
    seeds = None
    for label, (path, policy) in sources.items():
        rows = _rows(path, policy)
        assert seeds is None or {r["seed"] for r in rows} == seeds, label
        seeds = {r["seed"] for r in rows}
        n, wins = len(rows), sum(r["is_success"] == "True" for r in rows)
        safe = sum(is_safe(r["outcome"]) for r in rows)
        low, high = wilson_interval(wins, n)
        by_kind = [str(sum(r["is_success"] == "True" for r in rows if r["obstacle_kind"] == k)) for k in V2_KINDS]
        cells = [label, f"{100 * wins / n:.1f}% ({wins}/{n})", f"[{100 * low:.1f}%, {100 * high:.1f}%]", f"{100 * safe / n:.1f}%", *by_kind]
        assert "| " + " | ".join(cells) + " |" in table, (label, cells)


def _sidebar_titles(site: Path) -> dict[str, str]:
    """Every page the toctrees reach from the index -> its title, from the build's environment."""
    import pickle

    with open(site.parent / "doctrees" / "environment.pickle", "rb") as handle:
        env = pickle.load(handle)
    reached, todo = set(), [env.config.root_doc]
    while todo:
        page = todo.pop()
        if page not in reached:
            reached.add(page)
            todo += env.toctree_includes.get(page, [])
    return {page: env.titles[page].astext() for page in sorted(reached)}


@needs_sphinx
def test_every_page_of_the_sidebar_has_its_own_human_title(site):
    titles = _sidebar_titles(site)
    assert "results/v1-gsde-task-reward/give-way-threshold" in titles  # the committed results' pages are reached
    paths = {page: title for page, title in titles.items() if "/" in title or re.search(r"\.(md|py|json|csv)$", title)}
    assert not paths, f"pages titled with a file path: {paths}"
    pages_of = {}
    for page, title in titles.items():
        pages_of.setdefault(title, []).append(page)
    shared = {title: pages for title, pages in pages_of.items() if len(pages) > 1}
    assert not shared, f"pages sharing one title: {shared}"


def test_the_quick_start_s_stable_baselines3_example_is_the_residual_set_up_and_eval_reads_its_save(tmp_path):
    """The plain stable-baselines3 example of docs/quickstart.md, run with one rollout (the timestep
    count substituted): PPO with the LipmPush-v3 entry's hyperparameters and exploration noise,
    saved where ``lipm-push eval --model-dir`` finds model and statistics."""
    import pickle

    import numpy as np
    from stable_baselines3 import PPO

    from lipm_push_env import cli
    from lipm_push_env.experiments.models import find_model
    from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATH, PPO_ARGS, load_config

    page = (ROOT / "docs" / "quickstart.md").read_text(encoding="utf-8")
    section = page[page.index("## Train with stable-baselines3"):]
    code = section[section.index("```python\n") + len("```python\n"):section.index("\n```", section.index("```python"))]
    assert "model.learn(400_000," in code and len(code.strip().splitlines()) <= 20
    result = subprocess.run([sys.executable, "-c", code.replace("400_000", "64")], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    source = find_model(tmp_path / "runs" / "sb3")
    assert source.vecnormalize_path is not None and source.algo == "ppo"
    model, config = PPO.load(source.model_path, device="cpu"), load_config(DEFAULT_CONFIG_PATH, "LipmPush-v3")
    same = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm")
    assert {name: getattr(model, name) for name in same} == {name: getattr(config, name) for name in same} and set(same) < set(PPO_ARGS)
    assert model.lr_schedule(1.0) == config.learning_rate and model.n_envs == config.n_envs
    with source.vecnormalize_path.open("rb") as stream:
        stats = pickle.load(stream)
    assert (stats.norm_obs, stats.norm_reward, stats.gamma) == (config.normalize_obs, config.normalize_reward, config.gamma)
    # One update after the zero start: the noise is still the entry's, per action entry.
    np.testing.assert_allclose(model.policy.log_std.detach().numpy(), config.action_log_std, atol=0.05)
    out = tmp_path / "eval"
    assert cli.main(["eval", "--model-dir", str(tmp_path / "runs" / "sb3"), "--env-id", "LipmPush-v3", "--policies", "residual", "--episodes", "8",
                     "--workers", "1", "--examples", "0", "--no-progress", "--out-dir", str(out)]) == 0
