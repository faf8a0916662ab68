"""The study's figures and Markdown report, from its runs and ``summary.json`` (see :mod:`lipm_push_env.experiments.study`).

- ``curves.png``: validation task success against env steps, every seed thin, the mean of the
  seeds thick with its 95% interval over seeds (Student t), the baselines as horizontal lines;
- ``rliable.png``: IQM and mean success over seeds and obstacle kinds with stratified-bootstrap
  95% intervals, and the probability that ``residual`` improves on each other policy;
- ``profiles.png``: rliable's performance profiles (the fraction of runs x kinds above each score);
- ``report.md``: the tables of all of it, with every figure as measured.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import plotting
from .study_stats import interval_over_seeds, median_seed, score_matrices

_DPI = 110
_COLOURS = {"residual": "tab:blue", "direct": "tab:orange", "analytic": "k", "constant": "tab:green", "no_arm": "tab:red"}


def _curves(runs: Sequence[Mapping[str, Any]], baselines: Mapping[str, Any], path: Path) -> Path:
    fig = plotting.figure(7.5, 4.2)
    ax = fig.add_subplot()
    for method in dict.fromkeys(r["method"] for r in runs):
        mine = [r for r in runs if r["method"] == method and r["curve"]]
        colour = _COLOURS.get(method, "tab:purple")
        for r in mine:
            ax.plot([p["steps"] for p in r["curve"]], [p["success"] for p in r["curve"]], color=colour, lw=0.7, alpha=0.4)
        steps = sorted(set.intersection(*({p["steps"] for p in r["curve"]} for r in mine))) if mine else []
        if steps:
            per_step = [[next(p["success"] for p in r["curve"] if p["steps"] == s) for r in mine] for s in steps]
            mean, low, high = np.array([interval_over_seeds(v) for v in per_step]).T
            ax.plot(steps, mean, color=colour, lw=2.0, label=f"{method} (mean of {len(mine)} seeds)")
            if len(mine) > 1:  # one seed has no spread to draw
                ax.fill_between(steps, low, high, color=colour, alpha=0.15)
    for name, rates in baselines.items():
        ax.axhline(rates["success"], color=_COLOURS.get(name, "0.5"), ls="--", lw=1.0, label=f"{name} {rates['success']:.1%}")
    ax.set_xlabel("env steps of training")
    ax.set_ylabel("task success on the validation set")
    ax.set_ylim(0.0, 1.0)
    ax.set_title("Learning curves (bands: 95% interval over seeds)")
    ax.legend(fontsize=7, loc="lower right")
    return plotting.save(fig, path, _DPI)


def _intervals(summary: Mapping[str, Any], path: Path) -> Path:
    statistics = summary["rliable"]
    names = list(statistics["iqm"])
    fig = plotting.figure(10.0, 0.9 + 0.45 * len(names))
    axes = fig.subplots(1, 3)
    for ax, key, title in ((axes[0], "iqm", "IQM success"), (axes[1], "mean", "mean success")):
        for i, name in enumerate(names):
            value, (low, high) = statistics[key][name]["value"], statistics[key][name]["ci"]
            ax.plot([low, high], [i, i], color=_COLOURS.get(name, "0.4"), lw=6, alpha=0.6, solid_capstyle="butt")
            ax.plot(value, i, "|", color="k", ms=12)
        ax.set_yticks(range(len(names)), names)
        ax.set_xlim(0.0, 1.0)
        ax.set_title(title, fontsize=9)
    ax = axes[2]
    poi = statistics["probability_of_improvement"]
    for i, other in enumerate(poi):
        value, (low, high) = poi[other]["value"], poi[other]["ci"]
        ax.plot([low, high], [i, i], color=_COLOURS.get(other, "0.4"), lw=6, alpha=0.6, solid_capstyle="butt")
        ax.plot(value, i, "|", color="k", ms=12)
    ax.set_yticks(range(len(poi)), [f"over {o}" for o in poi])
    ax.axvline(0.5, color="0.6", ls=":")
    ax.axvline(0.75, color="0.6", ls="--", lw=0.8)
    ax.set_xlim(0.0, 1.0)
    ax.set_title("P(residual > X)", fontsize=9)
    fig.suptitle(f"rliable: stratified bootstrap 95% intervals ({statistics['reps']} reps; tasks: {statistics['tasks']})", fontsize=9)
    return plotting.save(fig, path, _DPI)


def _profiles(runs: Sequence[Mapping[str, Any]], summary: Mapping[str, Any], path: Path) -> Path:
    from rliable import library as rly

    matrices = score_matrices(runs, summary["baselines"])
    thresholds = np.linspace(0.0, 1.0, 51)
    profiles, intervals = rly.create_performance_profile(matrices, thresholds)
    fig = plotting.figure(6.0, 4.0)
    ax = fig.add_subplot()
    for name, profile in profiles.items():
        colour = _COLOURS.get(name, "0.4")
        ax.plot(thresholds, profile, color=colour, label=name)
        ax.fill_between(thresholds, intervals[name][0], intervals[name][1], color=colour, alpha=0.15)
    ax.set_xlabel("task success per obstacle kind, tau")
    ax.set_ylabel("fraction of runs x kinds with success > tau")
    ax.set_title("Performance profiles (rliable)")
    ax.legend(fontsize=7)
    return plotting.save(fig, path, _DPI)


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{value:.1%}"


def _first_reaching(curve: Sequence[Mapping[str, Any]], level: float) -> int | None:
    return next((p["steps"] for p in curve if p["success"] >= level), None)


def write_study_report(out: Path, config, runs: Sequence[Mapping[str, Any]], summary: Mapping[str, Any]) -> Path:
    """Write the figures and ``report.md`` of a study (its :class:`~lipm_push_env.experiments.study.StudyConfig`,
    runs and summary) into ``out``; return the report's path."""
    from .stats import wilson_interval

    baselines, validation = summary["baselines"], summary["baselines_validation"]
    _curves(runs, validation, out / "curves.png")
    _intervals(summary, out / "rliable.png")
    _profiles(runs, summary, out / "profiles.png")
    kinds = list(next(iter(baselines.values()))["success_by_kind"])
    n = config.eval_episodes
    lines = [
        f"# {config.env_id}: {' vs '.join(config.methods)} vs the baselines",
        "",
        f"Runs: {', '.join(config.methods)} x seeds {list(config.seeds)} x {len(config.hyperparameters)} hyperparameter point(s), "
        f"{config.timesteps} env steps each, a checkpoint every {config.checkpoint_freq}. Learning curves on a validation set of "
        f"{config.validation_episodes} scenarios (reset seeds from 900000), final scores on the evaluation set of {n} scenarios "
        "(reset seeds from 1000000, the set of `lipm-push eval`), both disjoint from training's. Success is the task success of "
        f"{config.env_id}'s rules; safe is no collision and no fall. Intervals of single policies: 95% Wilson over episodes; over seeds: 95% Student t.",
        "",
        "## Final evaluation",
        "",
        "| policy | seed | success | 95% interval | safe | " + " | ".join(kinds) + " | train steps | train time |",
        "|" + "---|" * (7 + len(kinds)),
    ]
    for name, rates in baselines.items():
        low, high = wilson_interval(round(rates["success"] * rates["n"]), rates["n"])
        lines.append(
            f"| {name} | - | {_pct(rates['success'])} | [{low:.1%}, {high:.1%}] | {_pct(rates['safe'])} | "
            + " | ".join(_pct(rates["success_by_kind"].get(k)) for k in kinds) + " | - | - |"
        )
    for r in runs:
        final = r["final"]
        low, high = wilson_interval(round(final["success"] * final["n"]), final["n"])
        lines.append(
            f"| {r['method']} | {r['seed']} | {_pct(final['success'])} | [{low:.1%}, {high:.1%}] | {_pct(final['safe'])} | "
            + " | ".join(_pct(final["success_by_kind"].get(k)) for k in kinds)
            + f" | {r['train_timesteps']} | {r['train_wall_time_s'] / 60:.1f} min |"
        )
    lines += ["", "| method | mean success over seeds | 95% interval | mean safe |", "|---|---|---|---|"]
    for method, entry in summary["methods"].items():
        s = entry["success"]
        lines.append(f"| {method} | {s['mean']:.1%} | [{s['low']:.1%}, {s['high']:.1%}] | {entry['safe']['mean']:.1%} |")
    statistics = summary["rliable"]
    lines += ["", "## rliable", "", "| policy | IQM | 95% CI | mean | 95% CI |", "|---|---|---|---|---|"]
    for name in statistics["iqm"]:
        iqm, mean = statistics["iqm"][name], statistics["mean"][name]
        lines.append(f"| {name} | {iqm['value']:.3f} | [{iqm['ci'][0]:.3f}, {iqm['ci'][1]:.3f}] | {mean['value']:.3f} | [{mean['ci'][0]:.3f}, {mean['ci'][1]:.3f}] |")
    if statistics["probability_of_improvement"]:
        lines += ["", "| probability that residual improves on | value | 95% CI | >= 0.75 |", "|---|---|---|---|"]
        for other, poi in statistics["probability_of_improvement"].items():
            lines.append(f"| {other} | {poi['value']:.3f} | [{poi['ci'][0]:.3f}, {poi['ci'][1]:.3f}] | {'yes' if poi['value'] >= 0.75 else 'no'} |")
    analytic = validation.get("analytic", {}).get("success")
    if analytic is not None:
        lines += ["", "## Sample efficiency", "", f"Env steps until the validation success first reaches the analytic controller's {analytic:.1%}:", ""]
        for r in runs:
            reached = _first_reaching(r["curve"], analytic)
            lines.append(f"- {r['run']}: {reached if reached is not None else 'not within ' + str(config.timesteps)}")
    if any(r["method"] == "residual" for r in runs):
        chosen = median_seed(runs)
        lines += ["", f"The median residual seed by its last validation score is seed {chosen['seed']} "
                  f"({chosen['curve'][-1]['success']:.1%} on validation, {chosen['final']['success']:.1%} on evaluation)."]
    lines += [
        "", "![learning curves](curves.png)", "", "![rliable intervals](rliable.png)", "", "![performance profiles](profiles.png)", "",
        f"Machine: {summary['machine'].get('cpu', '?')}, {summary['machine'].get('cpu_count', '?')} CPUs.", "",
    ]
    path = out / "report.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
