"""The evaluation report: a Markdown summary, an HTML page, per-episode CSV and JSON, PNG figures.

:func:`write_report` turns the :class:`~lipm_push_env.experiments.results.EpisodeResult` list of an
evaluation into ``report.md`` and ``report.html`` (the same content; the HTML links the PNGs in
``figures/`` by relative paths), ``episodes.csv`` and ``episodes.json``. The figures are drawn
with matplotlib's Agg canvas, so no display is needed: the success rate per kind with 95 %
Wilson intervals, heatmaps of success over mass x friction and kind x contact phase, the outcome
counts, and for each scenario with recorded trajectories the paper's figure types (phase plane
with orbital-energy level sets, base position, arm force, hand position, ZMP in the support).
"""

from __future__ import annotations

import csv
import dataclasses
import html
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from lipm_push_env.core import lipm
from lipm_push_env.envs.outcomes import DEMAND_RULES, OUTCOMES
from lipm_push_env.envs.registration import VERSIONS
from lipm_push_env.envs.tasks import task_spec
from lipm_push_env.experiments import plotting
from lipm_push_env.experiments.results import RECORD_FIELDS, EpisodeResult
from lipm_push_env.experiments.stats import (
    DIMENSIONS,
    Binning,
    Rate,
    breakdown,
    heatmap_counts,
    kinds_of,
    outcome_counts,
    policies_of,
    safety_rates,
    sign_test_p,
    strata,
    success_rates,
    verdict,
)

FIGURE_DIR = "figures"
_DPI = 110
_OUTCOME_COLOURS = {"stopped": "tab:green", "pushed_through": "tab:blue", "stalled": "tab:orange", "collided": "tab:red", "fell": "tab:purple", "timeout": "tab:gray", "late": "tab:olive"}
_NO_EPISODE = "-"
NOT_FIXED_RULES = frozenset({"residual", "direct", "student", "teacher", "oracle", "privileged"})
"""The policies a verdict does not count among the fixed rules: the learned ones (they load a
trained model) and the privileged ones (the oracle, told the obstacle's class, the demand-told
rule and the teacher, told what no robot is)."""


@dataclasses.dataclass(frozen=True)
class ReportFiles:
    """Where :func:`write_report` wrote each part."""

    markdown: Path
    html: Path
    csv: Path
    json: Path
    figures: tuple[Path, ...]


# A report is a list of blocks, rendered once as Markdown and once as HTML:
# ("h1" | "h2" | "h3" | "p", text), ("ul", [items]), ("table", header, rows), ("img", relative path, caption).


def _markdown(blocks: list[tuple]) -> str:
    def cell(text) -> str:
        return str(text).replace("|", "\\|")

    lines = []
    for kind, *content in blocks:
        if kind in ("h1", "h2", "h3"):
            lines += ["#" * int(kind[1]) + " " + content[0], ""]
        elif kind == "p":
            lines += [content[0], ""]
        elif kind == "ul":
            lines += [f"- {item}" for item in content[0]] + [""]
        elif kind == "table":
            header, rows = content
            lines.append("| " + " | ".join(map(cell, header)) + " |")
            lines.append("|" + "---|" * len(header))
            lines += ["| " + " | ".join(map(cell, row)) + " |" for row in rows]
            lines.append("")
        else:
            lines += [f"![{content[1]}]({content[0]})", ""]
    return "\n".join(lines)


_STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:left}"
    "th{background:#eee}img{max-width:100%}figure{margin:1em 0}figcaption{color:#555;font-size:0.9em}"
)


def _html(blocks: list[tuple], title: str) -> str:
    e = html.escape
    body = []
    for kind, *content in blocks:
        if kind in ("h1", "h2", "h3", "p"):
            body.append(f"<{kind}>{e(content[0])}</{kind}>")
        elif kind == "ul":
            body.append("<ul>" + "".join(f"<li>{e(item)}</li>" for item in content[0]) + "</ul>")
        elif kind == "table":
            header, rows = content
            head = "<tr>" + "".join(f"<th>{e(str(h))}</th>" for h in header) + "</tr>"
            cells = "".join("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>" for row in rows)
            body.append(f"<table><thead>{head}</thead><tbody>{cells}</tbody></table>")
        else:
            path, caption = content
            body.append(f'<figure><img src="{e(path)}" alt="{e(caption)}"><figcaption>{e(caption)}</figcaption></figure>')
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{e(title)}</title>\n'
        f"<style>{_STYLE}</style>\n</head>\n<body>\n" + "\n".join(body) + "\n</body>\n</html>\n"
    )


# ---------------------------------------------------------------- tables


def _cell(rate: Rate | None) -> str:
    return _NO_EPISODE if rate is None else str(rate)


def _rate_table(results: Sequence[EpisodeResult]) -> tuple:
    rows = []
    safety = safety_rates(results)
    for policy, rate in success_rates(results).items():
        low, high = rate.interval
        safe = safety[policy]
        safe_low, safe_high = safe.interval
        rows.append([
            policy, rate.successes, rate.n, f"{rate.rate:.1%}", f"[{low:.1%}, {high:.1%}]",
            f"{safe.rate:.1%}", f"[{safe_low:.1%}, {safe_high:.1%}]",
        ])
    header = ["policy", "successes", "episodes", "success rate", "95% Wilson interval", "safe (no collision, no fall)", "95% Wilson interval"]
    return ("table", header, rows)


def _breakdown_table(results: Sequence[EpisodeResult], dimension: str, binning: Binning) -> tuple:
    table = breakdown(results, dimension, binning)
    policies = list(table)
    rows = [[label] + [_cell(table[p][label]) for p in policies] for label in strata(dimension, binning, results)]
    return ("table", [DIMENSIONS[dimension][0]] + policies, rows)


def _outcome_table(results: Sequence[EpisodeResult]) -> tuple:
    counts = outcome_counts(results)
    rows = [[policy] + [by[o] for o in OUTCOMES] + [sum(by.values())] for policy, by in counts.items()]
    return ("table", ["policy", *OUTCOMES, "total"], rows)


def best_fixed_rule(results: Sequence[EpisodeResult], candidate: str) -> str | None:
    """The policy of ``results`` with the highest success rate that is neither ``candidate``
    nor in :data:`NOT_FIXED_RULES` (the first of a tie in the results' order), or None."""
    rates = success_rates(results)
    rules = [p for p in policies_of(results) if p != candidate and p not in NOT_FIXED_RULES]
    return max(rules, key=lambda p: rates[p].rate, default=None)


def paired_counts(results: Sequence[EpisodeResult], candidate: str, baseline: str) -> tuple[int, int, int]:
    """(wins, losses, scenarios) of ``candidate`` against ``baseline`` on the scenarios both ran."""
    ok = {p: {r.scenario_id: r.is_success for r in results if r.policy == p} for p in (candidate, baseline)}
    shared = ok[candidate].keys() & ok[baseline].keys()
    wins = sum(ok[candidate][s] and not ok[baseline][s] for s in shared)
    losses = sum(ok[baseline][s] and not ok[candidate][s] for s in shared)
    return wins, losses, len(shared)


def _verdict_blocks(results: Sequence[EpisodeResult], candidate: str, baseline: str, against: str | None = None) -> list[tuple]:
    v = verdict(results, candidate, baseline)
    heading = ("h2", f"Verdict: {candidate} against {against or baseline}")
    if v is None:
        missing = [p for p in (candidate, baseline) if p not in policies_of(results)]
        why = f"the results hold no episode of {' or of '.join(map(repr, missing))}"
        if candidate in missing:
            why += " (no learned policy was evaluated: lipm-push eval --model-dir RUN adds one)"
        return [heading, ("p", f"No verdict: {why}.")]
    c_low, c_high = v.candidate_rate.interval
    b_low, b_high = v.baseline_rate.interval
    wins, losses, scenarios = paired_counts(results, candidate, baseline)
    overall = (
        f"{candidate}: {v.candidate_rate}; {baseline}: {v.baseline_rate}. "
        f"{candidate}'s rate is {'higher' if v.higher else 'not higher'} than {baseline}'s, and the 95% intervals "
        + ("do not overlap" if not v.overlap else f"overlap ([{c_low:.1%}, {c_high:.1%}] against [{b_low:.1%}, {b_high:.1%}])")
        + f". On the {scenarios} scenarios both ran, {candidate} wins {wins} and loses {losses} "
        f"(exact sign test p = {sign_test_p(wins, losses):.2g})."
    )
    kinds = [f"{kind}: {mine} against {theirs}" for kind, (mine, theirs) in v.by_kind.items()]
    worse = f"{candidate} is worse than {baseline} in: {', '.join(v.worse_kinds)}." if v.worse_kinds else (
        f"{candidate} is not worse than {baseline} in any obstacle kind."
    )
    unmet = [why for why, failed in (
        ("its rate is not higher", not v.higher),
        ("the intervals overlap", v.higher and v.overlap),
        (f"it is worse in {', '.join(v.worse_kinds)}", bool(v.worse_kinds)),
    ) if failed]
    conclusion = "Target met." if v.met else "Target not met: " + "; ".join(unmet) + "."
    return [heading, ("p", overall), ("ul", kinds), ("p", worse), ("p", conclusion)]


def _verdicts(results: Sequence[EpisodeResult], candidate: str, baseline: str) -> list[tuple]:
    """The verdict against ``baseline`` and, where another fixed rule does better, against the best fixed rule."""
    blocks = _verdict_blocks(results, candidate, baseline)
    best = best_fixed_rule(results, candidate)
    if candidate in policies_of(results) and best is not None and best != baseline:
        blocks += _verdict_blocks(results, candidate, best, against=f"the best fixed rule, {best}")
    return blocks


def success_definition(env_id: str | None) -> str:
    """What success means in ``env_id``'s episodes, from its task's rules and demand (any
    registered version's, so a new one needs no edit here); a generic sentence for None."""
    if env_id is None or env_id not in VERSIONS:
        return "Success is the environment's is_success at the episode's end"
    task = task_spec(VERSIONS[env_id].get("task", "v0"))
    return (
        f"Success on {env_id} is {task.rules.success_rule}; what an obstacle demands: "
        f"{DEMAND_RULES[task.demand]}"
    )


def _failure_blocks(results: Sequence[EpisodeResult], binning: Binning, lowest: int = 3) -> list[tuple]:
    blocks = [("h2", "Where each policy fails")]
    for policy in policies_of(results):
        mine = [r for r in results if r.policy == policy]
        failures = [r for r in mine if not r.is_success]
        if not failures:
            blocks.append(("p", f"{policy}: no failure in {len(mine)} episodes."))
            continue
        mix = ", ".join(f"{o} {n}" for o, n in outcome_counts(failures)[policy].items() if n)
        worst = sorted(
            (
                (rate.rate, -rate.n, DIMENSIONS[dimension][0], label, rate)
                for dimension in DIMENSIONS
                for label, rate in breakdown(mine, dimension, binning)[policy].items()
                if rate is not None
            ),
            key=lambda item: item[:2],
        )[:lowest]
        blocks.append(("p", f"{policy}: {len(failures)} failures in {len(mine)} episodes; their outcomes: {mix}."))
        blocks.append(("ul", [f"lowest success at {name} {label}: {rate}" for *_, name, label, rate in worst]))
    return blocks


# ---------------------------------------------------------------- figures


def _colours(policies: Sequence[str]) -> dict[str, str]:
    return {policy: f"C{i % 10}" for i, policy in enumerate(policies)}


def success_by_kind_figure(results: Sequence[EpisodeResult], path: Path) -> Path:
    """The report's bar chart of success by obstacle kind (and over all), a bar per policy with its
    95% Wilson interval, saved at ``path`` (also ``scripts/make_figures.py``'s for the docs)."""
    policies = policies_of(results)
    table = breakdown(results, "kind")
    overall = success_rates(results)
    kinds = kinds_of(results)
    groups = [*kinds, "all"]
    fig = plotting.figure(9, 4)
    ax = fig.add_subplot()
    width = 0.8 / len(policies)
    for i, policy in enumerate(policies):
        rates = [table[policy][k] for k in kinds] + [overall[policy]]
        for g, rate in enumerate(rates):
            if rate is None:
                continue
            x = g - 0.4 + width * (i + 0.5)
            low, high = rate.interval
            ax.bar(x, rate.rate, width, color=_colours(policies)[policy], label=policy if g == len(groups) - 1 else None)
            ax.errorbar(x, rate.rate, yerr=[[rate.rate - low], [high - rate.rate]], color="k", capsize=3, lw=1)
    ax.set_xticks(range(len(groups)), groups)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title("Success by obstacle kind (bars: 95% Wilson intervals)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return plotting.save(fig, path, _DPI)


HEATMAP_COLUMNS = 2
"""Panels per row of a heatmap figure: one panel per policy, two abreast, so that the figure
stays about as tall as wide and its cells' text reads at a page's width."""


def _heatmap_figure(results: Sequence[EpisodeResult], rows: str, columns: str, binning: Binning, path: Path) -> Path:
    policies = policies_of(results)
    ncols = min(HEATMAP_COLUMNS, len(policies))
    nrows = -(-len(policies) // ncols)
    fig = plotting.figure(4.6 * ncols + 1.0, 3.6 * nrows + 0.5)
    grid = fig.subplots(nrows, ncols, squeeze=False)
    axes = grid.ravel()[: len(policies)]
    for unused in grid.ravel()[len(policies) :]:
        fig.delaxes(unused)
    image = None
    for ax, policy in zip(axes, policies):
        successes, episodes = heatmap_counts(results, policy, rows, columns, binning)
        rate = np.where(episodes > 0, successes / np.maximum(episodes, 1), np.nan)
        image = ax.imshow(rate, cmap="RdYlGn", vmin=0, vmax=1, origin="lower", aspect="auto")
        for (i, j), n in np.ndenumerate(episodes):
            text = f"{rate[i, j]:.0%}\n{successes[i, j]}/{n}" if n else "no\nepisode"
            ax.text(j, i, text, ha="center", va="center", fontsize=9)
        ax.set_xticks(range(episodes.shape[1]), strata(columns, binning, results), fontsize=9)
        ax.set_yticks(range(episodes.shape[0]), strata(rows, binning, results), fontsize=9)
        ax.set_xlabel(DIMENSIONS[columns][0])
        ax.set_ylabel(DIMENSIONS[rows][0])
        ax.set_title(policy)
    fig.colorbar(image, ax=list(axes), label="success rate", fraction=0.05)
    fig.suptitle(f"Success over {DIMENSIONS[rows][0]} x {DIMENSIONS[columns][0]}")
    return plotting.save(fig, path, _DPI)


def _outcome_figure(results: Sequence[EpisodeResult], path: Path) -> Path:
    counts = outcome_counts(results)
    policies = list(counts)
    fig = plotting.figure(9, 1.4 + 0.5 * len(policies))
    ax = fig.add_subplot()
    left = np.zeros(len(policies))
    for outcome in OUTCOMES:
        values = np.array([counts[p][outcome] for p in policies])
        ax.barh(policies, values, left=left, color=_OUTCOME_COLOURS[outcome], label=outcome)
        left += values
    ax.invert_yaxis()
    ax.set_xlabel("episodes")
    ax.set_title("Outcomes")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return plotting.save(fig, path, _DPI)


def _constant(trajectories: dict[str, dict[str, np.ndarray]], key: str) -> tuple[str, float] | None:
    """The first policy's value of a trajectory constant, with the policy's name."""
    for policy, trajectory in trajectories.items():
        if key in trajectory:
            return policy, float(trajectory[key])
    return None


def _level_sets(ax, trajectories: dict[str, dict[str, np.ndarray]]) -> None:
    """Orbital-energy contours on the phase plane: eq. 24 where the arm's spring is known, else eq. 13."""
    z_b = _constant(trajectories, "cog_height_m")
    if z_b is None:
        return
    (x_low, x_high), (v_low, v_high) = ax.get_xlim(), ax.get_ylim()
    x, v = np.meshgrid(np.linspace(x_low, x_high, 120), np.linspace(v_low, v_high, 120))
    constants = [_constant(trajectories, key) for key in ("contact_cog_x_m", "arm_stiffness_n_m", "robot_mass_kg")]
    spring = tuple(value for _, value in constants) if all(constants) else None
    energy = lipm.walking_orbital_energy(x, v, z_b[1], spring)
    if spring is None:
        label = "E level sets (eq. 13)"
    else:
        label = f"E_f level sets (eq. 24, k = {spring[1]:.3g} N/m of {constants[1][0]})"
    levels = np.unique(np.concatenate([np.linspace(energy.min(), energy.max(), 11)[1:-1], [0.0]]))
    contours = ax.contour(x, v, energy, levels=levels, colors="0.6", linewidths=0.6)
    ax.clabel(contours, fontsize=6, fmt="%.2g")
    ax.set_title(f"Phase plane; {label}", fontsize=9)
    ax.set_xlim(x_low, x_high)
    ax.set_ylim(v_low, v_high)


def _legend(ax, colours: dict[str, str], styles: Sequence[tuple[str, str]] = ()) -> None:
    """One entry per policy (its colour) and one per line style (what the line shows), not one per line."""
    handles = [Line2D([], [], color=c, label=p) for p, c in colours.items()]
    if len(styles) > 1:
        handles += [Line2D([], [], color="k", ls=style, label=what) for style, what in styles]
    ax.legend(handles=handles, fontsize=7)


def _time_panel(ax, trajectories, colours, keys_styles: Sequence[tuple[str, str, str]], ylabel: str, title: str) -> None:
    for policy, trajectory in trajectories.items():
        for key, style, _ in keys_styles:
            if key in trajectory:
                ax.plot(trajectory["t_s"], trajectory[key], style, color=colours[policy], lw=1.2)
        if "contact_time_s" in trajectory:
            ax.axvline(float(trajectory["contact_time_s"]), color=colours[policy], ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    _legend(ax, colours, [(style, what) for _, style, what in keys_styles])


def _zmp_panel(ax, trajectories, colours) -> None:
    for policy, trajectory in trajectories.items():
        t = trajectory["t_s"]
        if "support_min_m" in trajectory and "support_max_m" in trajectory:
            ax.fill_between(t, trajectory["support_min_m"], trajectory["support_max_m"], color=colours[policy], alpha=0.15, lw=0)
        if "zmp_x_m" in trajectory:
            ax.plot(t, trajectory["zmp_x_m"], color=colours[policy], lw=1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    ax.set_title("ZMP in the soles' support interval (shaded)", fontsize=9)
    _legend(ax, colours)


def _phase_panel(ax, trajectories, colours) -> None:
    for policy, trajectory in trajectories.items():
        if "cog_x_m" in trajectory and "cog_v_m_s" in trajectory:
            ax.plot(trajectory["cog_x_m"], trajectory["cog_v_m_s"], color=colours[policy], lw=1.2)
    ax.set_xlabel("COG x in the stance ankle's frame [m]")
    ax.set_ylabel("COG velocity [m/s]")
    ax.set_title("Phase plane", fontsize=9)
    ax.autoscale_view()
    _level_sets(ax, trajectories)
    _legend(ax, colours)


# panel -> (keys of which at least one trajectory needs all, how to draw it)
_PANELS = {
    "phase": (("cog_x_m", "cog_v_m_s"), _phase_panel),
    "base": (("base_x_m",), lambda ax, tr, c: _time_panel(
        ax, tr, c, [("base_x_m", "-", "base"), ("obstacle_x_m", "--", "obstacle")], "x [m]", "Base position (dotted: contact)")),
    "force": (("push_force_est_n",), lambda ax, tr, c: _time_panel(
        ax, tr, c, [("push_force_est_n", "-", "estimated"), ("push_force_true_n", "--", "true")], "force [N]", "Arm push force")),
    "hand": (("hand_x_base_m",), lambda ax, tr, c: _time_panel(
        ax, tr, c, [("hand_x_base_m", "-", "x"), ("hand_z_base_m", "--", "z")], "position [m]", "Arm tip in the base frame")),
    "zmp": (("zmp_x_m",), _zmp_panel),
    "energy": (("orbital_energy",), lambda ax, tr, c: _time_panel(
        ax, tr, c, [("orbital_energy", "-", "")], "energy [J/kg]", "Orbital energy (E before contact, E_f after)")),
}


def _example_figure(trajectories: dict[str, dict[str, np.ndarray]], title: str, path: Path) -> Path | None:
    """The paper's figure types for one scenario, every policy overlaid; panels without data are left out."""
    panels = [
        draw for keys, draw in _PANELS.values() if any(all(k in tr for k in keys) for tr in trajectories.values())
    ]
    if not panels:
        return None
    rows = (len(panels) + 1) // 2
    fig = plotting.figure(11, 3.4 * rows)
    colours = _colours(list(trajectories))
    for i, draw in enumerate(panels):
        draw(fig.add_subplot(rows, 2, i + 1), trajectories, colours)
    fig.suptitle(title, fontsize=10)
    return plotting.save(fig, path, _DPI)


def _describe(result: EpisodeResult) -> str:
    return (
        f"{result.obstacle_kind}, {result.obstacle_mass_kg:.3g} kg, friction {result.friction:.3g}, "
        f"damping {result.damping_n_s_m:.3g} N s/m, contact phase {result.contact_phase:.2f}"
    )


def _example_blocks(results: Sequence[EpisodeResult], out: Path, figures: list[Path]) -> list[tuple]:
    blocks = [("h2", "Example trajectories")]
    ids = sorted({r.scenario_id for r in results if r.trajectory is not None})
    if not ids:
        return blocks + [("p", "No trajectory was recorded.")]
    for sid in ids:
        mine = [r for r in results if r.scenario_id == sid]
        title = f"Scenario {sid}: {_describe(mine[0])}"
        blocks.append(("h3", title))
        blocks.append(("ul", [f"{r.policy}: {r.outcome}, final gap {r.final_gap_m:.3f} m, max push {r.max_push_force_n:.1f} N" for r in mine]))
        trajectories = {r.policy: r.trajectory for r in mine if r.trajectory is not None}
        path = _example_figure(trajectories, title, out / FIGURE_DIR / f"example_{sid:06d}.png")
        if path is None:
            blocks.append(("p", "The recorded trajectories hold none of the plotted series."))
        else:
            figures.append(path)
            blocks.append(("img", path.relative_to(out).as_posix(), title))
    return blocks


# ---------------------------------------------------------------- the report


def _write_tables(results: Sequence[EpisodeResult], csv_path: Path, json_path: Path) -> None:
    records = [r.to_record() for r in results]
    with open(csv_path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=RECORD_FIELDS)
        writer.writeheader()
        writer.writerows(records)
    json_path.write_text(json.dumps(records, indent=1) + "\n", encoding="utf-8")


def write_report(
    results: Sequence[EpisodeResult],
    out_dir: str | os.PathLike,
    *,
    binning: Binning | None = None,
    candidate: str = "residual",
    baseline: str = "analytic",
    title: str = "Success evaluation",
    env_id: str | None = None,
) -> ReportFiles:
    """Write the report of ``results`` into ``out_dir``; see the module's docstring for its parts.

    ``binning`` sets the mass, friction and phase bins (default: three bins over the values
    present); the verdict compares ``candidate`` with ``baseline`` and with the best fixed rule
    (:func:`best_fixed_rule`) on the same scenarios; ``env_id`` (the version the episodes ran
    on) states what success means there.
    """
    results = list(results)
    if not results or not all(isinstance(r, EpisodeResult) for r in results):
        raise ValueError("results must be a non-empty sequence of EpisodeResult")
    binning = binning or Binning.from_results(results)
    out = Path(out_dir)
    (out / FIGURE_DIR).mkdir(parents=True, exist_ok=True)
    files = ReportFiles(out / "report.md", out / "report.html", out / "episodes.csv", out / "episodes.json", ())
    _write_tables(results, files.csv, files.json)

    figure_dir = out / FIGURE_DIR
    figures = [
        success_by_kind_figure(results, figure_dir / "success_by_kind.png"),
        _heatmap_figure(results, "mass", "friction", binning, figure_dir / "heatmap_mass_friction.png"),
        _heatmap_figure(results, "kind", "phase", binning, figure_dir / "heatmap_kind_phase.png"),
        _outcome_figure(results, figure_dir / "outcomes.png"),
    ]
    link = {path.stem: path.relative_to(out).as_posix() for path in figures}
    scenarios = len({r.scenario_id for r in results})
    seeds = sorted({r.seed for r in results})
    blocks = [
        ("h1", title),
        ("p", (
            f"{len(results)} episodes: {len(policies_of(results))} policies ({', '.join(policies_of(results))}) on "
            f"{scenarios} scenarios, reset seeds {seeds[0]}-{seeds[-1]}. {success_definition(env_id)}. Safety is "
            "is_safe (no collision, no fall); intervals are 95% Wilson score intervals."
        )),
        ("h2", "Success and safety rates"),
        _rate_table(results),
        *_verdicts(results, candidate, baseline),
        ("h2", "Breakdown by obstacle kind"),
        _breakdown_table(results, "kind", binning),
        ("img", link["success_by_kind"], "Success by obstacle kind with 95% Wilson intervals"),
        ("h2", "Breakdown by mass, friction and contact phase"),
        ("h3", "Obstacle mass"),
        _breakdown_table(results, "mass", binning),
        ("h3", "Friction"),
        _breakdown_table(results, "friction", binning),
        ("img", link["heatmap_mass_friction"], "Success over mass and friction (cells: rate, successes/episodes)"),
        ("h3", "Contact phase"),
        _breakdown_table(results, "phase", binning),
        ("img", link["heatmap_kind_phase"], "Success over obstacle kind and contact phase"),
        ("h2", "Outcome counts"),
        _outcome_table(results),
        ("img", link["outcomes"], "Outcome counts per policy"),
        *_failure_blocks(results, binning),
        *_example_blocks(results, out, figures),
        ("h2", "Files"),
        ("ul", [f"{files.csv.name}, {files.json.name}: one row per episode", f"{FIGURE_DIR}/: the figures above"]),
    ]
    files.markdown.write_text(_markdown(blocks), encoding="utf-8")
    files.html.write_text(_html(blocks, title), encoding="utf-8")
    return dataclasses.replace(files, figures=tuple(figures))
