"""The ``lipm-push`` command line: one subcommand per job of the project."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from lipm_push_env.envs.registration import NEWEST_ENV_ID

# Subcommand name -> (module that implements it, one-line help). Each module provides
# ``add_arguments(parser)`` and ``run(args) -> int``; modules are imported only when used.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "paper-check": ("lipm_push_env.experiments.paper_check", "pure-LIPM consistency check against the paper's section 5"),
    "walk": ("lipm_push_env.experiments.walking", "walk N steps on flat ground: walk.json, plots, optional video"),
    "reproduce": ("lipm_push_env.experiments.reproduce", "the paper's section-5 experiment (wall, board, sliding box, no arm): results.json, table, Figs. 7-12"),
    "train": ("lipm_push_env.experiments.training", f"PPO training of the residual agent on {NEWEST_ENV_ID} (or --env-id; hyperparameters from lipm_push_env/hyperparams/ppo.yaml)"),
    "bench": ("lipm_push_env.experiments.benchmark", f"speed of {NEWEST_ENV_ID} (or --env-id): env steps/s, real-time factor, env.step vs raw mj_step, profile"),
    "eval": ("lipm_push_env.experiments.episodes", f"the baselines and the shipped policies (analytic, residual, no-arm, constant; v2 adds tuned, identify, oracle), or any stable-baselines3 model, on a seeded scenario set of {NEWEST_ENV_ID} (or --env-id): HTML/Markdown report"),
    "study": ("lipm_push_env.experiments.study", "learned methods (residual, direct, memory, sac) vs the baselines over seeds (v1, or --env-id): learning curves, rliable statistics, report"),
    "robustness": ("lipm_push_env.experiments.robustness", "one perturbation at a time (mass, delay, force noise and bias, friction, board stiffness) for any policy: table and figure"),
    "constant": ("lipm_push_env.experiments.constant", "grid search of the best constant action on training seeds: the baseline a learned policy must beat"),
    "tune": ("lipm_push_env.experiments.tuning", "Optuna search on training seeds of the best constant action or the best tuned controller (v2's constant and tuned baselines)"),
    "audit": ("lipm_push_env.experiments.audit", "which evaluation scenarios some policy solves: a grid of constants in hindsight and the policies of eval folders (the task's feasibility)"),
    "paired": ("lipm_push_env.experiments.paired", "policies evaluated on the same scenarios, paired against a base: success, safety, wins and losses, exact sign test"),
    "oracle": ("lipm_push_env.experiments.oracle", "what knowing the obstacle kind is worth, before contact or from it: privileged per-kind constants vs the baselines on v1"),
}


USAGE_ERROR = 2
"""The exit code of a mistake on the command line (argparse's)."""


class Parser(argparse.ArgumentParser):
    """argparse's parser, but a mistake is one line, ``lipm-push eval: error: ...``, and exit code 2,
    without the usage (which ``--help`` prints)."""

    def error(self, message: str):
        self.exit(USAGE_ERROR, f"{self.prog}: error: {message}\n")


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with each option's default, unless it has none (None, a switch's False, an empty
    list) or its help already says it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        none = action.default is None or action.default is False or action.default == argparse.SUPPRESS or action.default == []
        if none or "default" in text or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser. Only the ``only`` subcommand's options are built (and its module imported), so
    a command does not pay for importing every other one (torch among them); without it (``lipm-push
    --help``) the subcommands are listed with their one-line help and nothing is imported."""
    parser = Parser(prog="lipm-push", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sub_parser = sub.add_parser(name, help=help_text, description=help_text, formatter_class=HelpFormatter)
        if name == only:
            importlib.import_module(module_name).add_arguments(sub_parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the subcommand ``argv`` names. A ValueError from it (the subcommands check their input
    with one) is a one-line error, ``lipm-push COMMAND: error: ...``, and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    only = argv[0] if argv and argv[0] in SUBCOMMANDS else None
    args = build_parser(only).parse_args(argv)
    module = importlib.import_module(SUBCOMMANDS[args.command][0])
    try:
        return int(module.run(args) or 0)
    except ValueError as error:
        print(f"lipm-push {args.command}: error: {error}", file=sys.stderr)
        return USAGE_ERROR


if __name__ == "__main__":
    raise SystemExit(main())
