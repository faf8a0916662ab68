"""v3's learning study read together: every learner's seeds against the best fixed rule, the
analytic controller and the privileged ceiling, paired on the evaluation set's scenarios.

    python scripts/v3_study.py results/v3-study [--best-fixed identify_excite] [--reps 2000]
        [--json results/v3-study/summary.json] [--outcomes results/v3-study/outcomes.csv]

``results/v3-study`` holds one ``lipm-push study --env-id LipmPush-v3`` folder per learner
(``residual``, ``memory``, ``sac``, ``direct``: any that exist, each with ``study.json``); their
baselines are the first folder's ``baselines/evaluation``. Per run: success with its 95% Wilson
interval, safety, successes per obstacle kind, and the exact sign test of the scenarios it wins
and loses against the best fixed rule and against analytic. Per learner: the mean over seeds
with its Student-t interval, rliable's IQM (tasks: the obstacle kinds) with its stratified
bootstrap interval, and the probability of improvement over the best fixed rule. Prints Markdown;
``--json`` writes the figures, ``--outcomes`` one row per scenario with every policy's outcome
(the record that stays where the bulky episode stores do not).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from lipm_push_env.envs.outcomes import is_safe
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS
from lipm_push_env.experiments.evaluation import episode_records
from lipm_push_env.experiments.stats import sign_test_p, wilson_interval
from lipm_push_env.experiments.study_stats import interval_over_seeds, median_seed, probability_of_improvement, rliable_statistics

LEARNERS = ("residual", "memory", "sac", "direct")
"""The study's learners, in the order the tables list them."""
PRIVILEGED = ("oracle", "privileged")


def read_runs(study_dir: Path) -> dict[str, list[dict]]:
    """learner -> its finished runs (``done.json`` records with their final episodes under ``episodes``), by seed."""
    learners = {}
    for learner in LEARNERS:
        folder = study_dir / learner
        if not (folder / "study.json").is_file():
            continue
        runs = []
        for done in sorted((folder / "runs").glob("*/done.json")):
            record = json.loads(done.read_text(encoding="utf-8"))
            try:
                (episodes,) = episode_records(done.parent / "final").values()
            except FileNotFoundError:
                raise SystemExit(f"{done.parent} has no final/episodes.jsonl: run its study again to evaluate it") from None
            runs.append({**record, "episodes": episodes})
        if runs:
            learners[learner] = sorted(runs, key=lambda r: r["seed"])
    return learners


def successes(episodes: dict[int, dict]) -> dict[int, bool]:
    return {sid: bool(r["is_success"]) for sid, r in episodes.items()}


def paired(ours: dict[int, bool], base: dict[int, bool]) -> tuple[int, int, float]:
    """(wins, losses, exact sign test p) of ``ours`` against ``base`` on the same scenarios."""
    if set(ours) != set(base):
        raise SystemExit("paired episodes must be of the same scenarios")
    wins = sum(ok and not base[s] for s, ok in ours.items())
    losses = sum(base[s] and not ok for s, ok in ours.items())
    return wins, losses, sign_test_p(wins, losses)


def rate(episodes: dict[int, dict]) -> str:
    n, k = len(episodes), sum(successes(episodes).values())
    low, high = wilson_interval(k, n)
    return f"{k / n:.1%} [{low:.1%}, {high:.1%}]"


def safe_rate(episodes: dict[int, dict]) -> float:
    return sum(is_safe(r["outcome"]) for r in episodes.values()) / len(episodes)


def by_kind(episodes: dict[int, dict], kinds: list[str]) -> list[int]:
    return [sum(r["is_success"] for r in episodes.values() if r["obstacle_kind"] == kind) for kind in kinds]


def kind_rates(episodes: dict[int, dict], kinds: list[str]) -> dict[str, float]:
    counts = {kind: [r["is_success"] for r in episodes.values() if r["obstacle_kind"] == kind] for kind in kinds}
    return {kind: float(np.mean(values)) for kind, values in counts.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study_dir", type=Path)
    parser.add_argument("--best-fixed", default="identify_excite", help="the best fixed rule every run is paired with (default %(default)s)")
    parser.add_argument("--reps", type=int, default=2000, help="rliable's bootstrap repetitions (default %(default)s)")
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    parser.add_argument("--outcomes", type=Path, default=None, help="write every scenario's outcomes here (CSV)")
    args = parser.parse_args(argv)

    learners = read_runs(args.study_dir)
    if not learners:
        raise SystemExit(f"{args.study_dir} holds no finished run of {', '.join(LEARNERS)}")
    baselines = episode_records(args.study_dir / next(iter(learners)) / "baselines" / "evaluation")
    for name in (args.best_fixed, "analytic"):
        if name not in baselines:
            raise SystemExit(f"the baselines hold no {name!r} (they hold {sorted(baselines)})")
    ids = sorted(baselines["analytic"])
    kinds = [kind for kind in OBSTACLE_KINDS if any(r["obstacle_kind"] == kind for r in baselines["analytic"].values())]
    best, analytic = successes(baselines[args.best_fixed]), successes(baselines["analytic"])
    out = sys.stdout

    out.write("| policy | seed | task success [95% Wilson] | safe | " + " | ".join(kinds)
              + f" | vs {args.best_fixed}: wins / losses, p | vs analytic: wins / losses, p | train steps, min |\n")
    out.write("|" + " --- |" * (7 + len(kinds)) + "\n")
    for name, episodes in sorted(baselines.items(), key=lambda item: -sum(successes(item[1]).values())):
        out.write(f"| {name} | - | {rate(episodes)} | {safe_rate(episodes):.1%} | " + " | ".join(map(str, by_kind(episodes, kinds)))
                  + " | - | - | - |\n")
    figures: dict = {"best_fixed": args.best_fixed, "n_scenarios": len(ids), "kinds": kinds, "learners": {}, "baselines": {}}
    for name, episodes in baselines.items():
        figures["baselines"][name] = {"success": sum(successes(episodes).values()) / len(ids), "safe": safe_rate(episodes),
                                      "success_by_kind": kind_rates(episodes, kinds)}
    for learner, runs in learners.items():
        for run in runs:
            if sorted(run["episodes"]) != ids:
                raise SystemExit(f"{learner} seed {run['seed']} played other scenarios than the baselines")
            ours = successes(run["episodes"])
            w, l, p = paired(ours, best)
            wa, la, pa = paired(ours, analytic)
            out.write(f"| {learner} | {run['seed']} | {rate(run['episodes'])} | {safe_rate(run['episodes']):.1%} | "
                      + " | ".join(map(str, by_kind(run["episodes"], kinds)))
                      + f" | {w} / {l}, {p:.2g} | {wa} / {la}, {pa:.2g} | {run['train_timesteps']}, {run['train_wall_time_s'] / 60:.1f} |\n")

    matrices = {learner: np.array([list(kind_rates(r["episodes"], kinds).values()) for r in runs]) for learner, runs in learners.items()}
    for name, episodes in baselines.items():
        matrices[name] = np.array([list(kind_rates(episodes, kinds).values())])
    aggregates = rliable_statistics(matrices, reps=args.reps)
    out.write("\n| learner | seeds | success, mean over seeds [95% t] | safe, mean | IQM over kinds [95% bootstrap] | "
              f"P(improvement) over {args.best_fixed} [95%] | over analytic | median seed (by validation) |\n")
    out.write("|" + " --- |" * 8 + "\n")
    for learner, runs in learners.items():
        values = [sum(successes(r["episodes"]).values()) / len(ids) for r in runs]
        mean, low, high = interval_over_seeds(values)
        safe = float(np.mean([safe_rate(r["episodes"]) for r in runs]))
        iqm = aggregates["iqm"][learner]
        poi = probability_of_improvement({k: matrices[k] for k in (learner, args.best_fixed, "analytic")}, learner, args.reps)
        shipped = median_seed(runs, learner)["seed"] if all(r["curve"] for r in runs) else runs[(len(runs) - 1) // 2]["seed"]
        out.write(f"| {learner} | {len(runs)} | {mean:.1%} [{low:.1%}, {high:.1%}] | {safe:.1%} | "
                  f"{iqm['value']:.1%} [{iqm['ci'][0]:.1%}, {iqm['ci'][1]:.1%}] | "
                  f"{poi[args.best_fixed]['value']:.2f} [{poi[args.best_fixed]['ci'][0]:.2f}, {poi[args.best_fixed]['ci'][1]:.2f}] | "
                  f"{poi['analytic']['value']:.2f} | {shipped} |\n")
        figures["learners"][learner] = {
            "seeds": {str(r["seed"]): {
                "success": values[i], "safe": safe_rate(r["episodes"]), "success_by_kind": kind_rates(r["episodes"], kinds),
                "vs_best_fixed": dict(zip(("wins", "losses", "p"), paired(successes(r["episodes"]), best))),
                "vs_analytic": dict(zip(("wins", "losses", "p"), paired(successes(r["episodes"]), analytic))),
                "train_timesteps": r["train_timesteps"], "train_wall_time_s": r["train_wall_time_s"],
            } for i, r in enumerate(runs)},
            "success": {"mean": mean, "low": low, "high": high}, "safe": safe, "iqm": iqm,
            "probability_of_improvement": poi, "median_seed": shipped,
        }
    out.write("\n| policy | IQM over kinds [95% bootstrap] |\n| --- | --- |\n")
    for name in baselines:
        iqm = aggregates["iqm"][name]
        out.write(f"| {name} | {iqm['value']:.1%} [{iqm['ci'][0]:.1%}, {iqm['ci'][1]:.1%}] |\n")
    figures["rliable"] = aggregates

    if args.json is not None:
        args.json.write_text(json.dumps(figures, indent=1) + "\n", encoding="utf-8")
    if args.outcomes is not None:
        columns = [*baselines, *(f"{learner}-s{r['seed']}" for learner, runs in learners.items() for r in runs)]
        played = {**baselines, **{f"{learner}-s{r['seed']}": r["episodes"] for learner, runs in learners.items() for r in runs}}
        with args.outcomes.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(["scenario_id", "seed", "obstacle_kind", "demand", *columns])
            for sid in ids:
                first = baselines["analytic"][sid]
                writer.writerow([sid, first["seed"], first["obstacle_kind"], first["demand"],
                                 *(f"{played[c][sid]['outcome']}:{int(played[c][sid]['is_success'])}" for c in columns)])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
