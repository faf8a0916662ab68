"""The ``lipm-push`` command line: one subcommand per job of the project."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

# Subcommand name -> (module that implements it, one-line help). Each module provides
# ``add_arguments(parser)`` and ``run(args) -> int``; modules are imported only when used.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "paper-check": ("lipm_push_env.experiments.paper_check", "pure-LIPM consistency check against the paper's section 5"),
    "walk": ("lipm_push_env.experiments.walking", "walk N steps on flat ground: walk.json, plots, optional video"),
    "reproduce": ("lipm_push_env.experiments.reproduce", "the paper's section-5 experiment (wall, board, sliding box, no arm): results.json, table, Figs. 7-12"),
    "train": ("lipm_push_env.experiments.training", "PPO training of the residual agent (hyperparameters from lipm_push_env/hyperparams/ppo.yaml)"),
    "bench": ("lipm_push_env.experiments.benchmark", "speed of LipmPush-v0 (or --env-id LipmPush-v1): env steps/s, real-time factor, env.step vs raw mj_step, profile"),
    "eval": ("lipm_push_env.experiments.episodes", "the baselines and the shipped policies (analytic, residual, no-arm, constant; v2 adds tuned, identify, oracle) on a seeded scenario set: HTML/Markdown report"),
    "study": ("lipm_push_env.experiments.study", "residual vs direct PPO vs the baselines over seeds (v1, or --env-id): learning curves, rliable statistics, report"),
    "robustness": ("lipm_push_env.experiments.robustness", "one perturbation at a time (mass, delay, force noise and bias, friction, board stiffness) for any policy: table and figure"),
    "constant": ("lipm_push_env.experiments.constant", "grid search of the best constant action on training seeds: the baseline a learned policy must beat"),
    "tune": ("lipm_push_env.experiments.tuning", "Optuna search on training seeds of the best constant action or the best tuned controller (v2's constant and tuned baselines)"),
    "audit": ("lipm_push_env.experiments.audit", "which evaluation scenarios some policy solves: a grid of constants in hindsight and the policies of eval folders (the task's feasibility)"),
    "paired": ("lipm_push_env.experiments.paired", "policies evaluated on the same scenarios, paired against a base: success, safety, wins and losses, exact sign test"),
    "oracle": ("lipm_push_env.experiments.oracle", "what knowing the obstacle kind is worth, before contact or from it: privileged per-kind constants vs the baselines on v1"),
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser. Only the ``only`` subcommand's options are built (and its module imported), so
    a command does not pay for importing every other one (torch among them); without it (``lipm-push
    --help``) the subcommands are listed with their one-line help and nothing is imported."""
    parser = argparse.ArgumentParser(prog="lipm-push", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sub_parser = sub.add_parser(name, help=help_text, description=help_text)
        if name == only:
            importlib.import_module(module_name).add_arguments(sub_parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    only = argv[0] if argv and argv[0] in SUBCOMMANDS else None
    args = build_parser(only).parse_args(argv)
    module = importlib.import_module(SUBCOMMANDS[args.command][0])
    return int(module.run(args) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
