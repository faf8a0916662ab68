"""The command line: every subcommand is listed, and listing them imports none of their modules."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from lipm_push_env import cli
from lipm_push_env.experiments.episodes import shipped_policy_dir


def test_top_level_help_lists_every_subcommand_without_importing_them():
    script = (
        "import sys\n"
        "from lipm_push_env import cli\n"
        "try:\n"
        "    cli.main(['--help'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "print(sorted(m for m in sys.modules if m in ('torch', 'stable_baselines3', 'mujoco', 'matplotlib')))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    for name in cli.SUBCOMMANDS:
        assert name in done.stdout
    assert done.stdout.strip().splitlines()[-1] == "[]"


def test_a_subcommand_builds_its_own_options_only():
    parser = cli.build_parser("bench")
    args = parser.parse_args(["bench", "--episodes", "2", "--repeats", "1"])
    assert args.command == "bench" and args.episodes == 2 and args.repeats == 1


def _subparser(name: str) -> argparse.ArgumentParser:
    (sub,) = [a for a in cli.build_parser(name)._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices[name]


def test_every_option_of_every_subcommand_has_help_and_help_shows_defaults():
    missing = [
        f"{name} {'/'.join(action.option_strings) or action.dest}"
        for name in cli.SUBCOMMANDS
        for action in _subparser(name)._actions
        if action.dest != "help" and not (action.help or "").strip()
    ]
    assert not missing, f"options without help text: {missing}"
    text = " ".join(_subparser("eval").format_help().split())
    assert "(default: 0)" in text and "(default: (1.0, 40.0))" in text and "400 on LipmPush-v2" in text
    assert "(default: None)" not in text and "(default: False)" not in text


def lipm_push(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lipm_push_env.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def assert_one_line_error(done: subprocess.CompletedProcess, command: str, *parts: str) -> None:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"lipm-push {command}: error: "), done.stderr
    for part in parts:
        assert part in lines[0], (part, lines[0])


@pytest.mark.parametrize(
    ("args", "parts"),
    [
        (("eval", "--policies", "foo"), ("invalid choice: 'foo'", "'analytic'", "'residual'")),
        (("eval", "--episodes", "0"), ("--episodes", "must be an integer >= 1, got 0")),
        (("eval", "--episodes", "-2"), ("--episodes", "got -2")),
        (("eval", "--episodes", "2"), ("at least one per obstacle kind (8: wall, sliding, viscous, board, door, person, sticking_box, padded_wall), got 2",)),
        (("eval", "--env-id", "LipmPush-v9"), ("invalid choice: 'LipmPush-v9'", "'LipmPush-v2'")),
        (("eval", "--model-dir", "no/such/run"), ("no/such/run does not exist",)),
        (("eval", "--algo", "ppo"), ("--algo and --vecnormalize describe --model-dir",)),
        (("eval", "--model-dir", shipped_policy_dir("LipmPush-v1"), "--policies", "analytic"), ("add residual to --policies",)),
        (("eval", "--mass-kg", "5", "1"), ("--mass-kg must have low <= high, got (5.0, 1.0)",)),
        (("bench", "--repeats", "0"), ("--repeats", "must be an integer >= 1, got 0")),
        (("train", "--out", "x", "--config", "no/such.yaml"), ("config file no/such.yaml does not exist",)),
    ],
)
def test_command_line_mistakes_are_one_line_errors(tmp_path, args, parts):
    assert_one_line_error(lipm_push(*args, cwd=tmp_path), args[0], *parts)


def test_resuming_an_evaluation_with_other_settings_names_the_flag(tmp_path):
    out = str(tmp_path / "eval")
    common = ("eval", "--env-id", "LipmPush-v2", "--policies", "analytic", "--workers", "1", "--examples", "0", "--no-progress", "--out-dir", out)
    assert cli.main([*common, "--episodes", "4"]) == 0
    assert_one_line_error(lipm_push(*common, "--episodes", "5"), "eval", "which is not in this scenario set", "pass --no-resume")
    assert lipm_push(*common, "--episodes", "5", "--no-resume").returncode == 0


def test_train_eval_bench_robustness_and_constant_default_to_the_newest_registered_version():
    from lipm_push_env.envs.registration import NEWEST_ENV_ID, VERSIONS
    from lipm_push_env.experiments import episodes, training

    assert NEWEST_ENV_ID == list(VERSIONS)[-1]
    assert training.DEFAULT_ENV_ID == NEWEST_ENV_ID
    assert cli.build_parser("bench").parse_args(["bench"]).env_id == NEWEST_ENV_ID
    for command in ("robustness", "constant"):
        assert cli.build_parser(command).parse_args([command]).env_id == NEWEST_ENV_ID, command
    args = cli.build_parser("eval").parse_args(["eval"])
    assert args.env_id is None and episodes.eval_model(args)[0] == NEWEST_ENV_ID
    # A run's record decides where it names the env; --env-id where given.
    args = cli.build_parser("eval").parse_args(["eval", "--model-dir", shipped_policy_dir("LipmPush-v1")])
    assert episodes.eval_model(args)[0] == "LipmPush-v1"
    args = cli.build_parser("eval").parse_args(["eval", "--model-dir", shipped_policy_dir("LipmPush-v1"), "--env-id", "LipmPush-v0"])
    assert episodes.eval_model(args)[0] == "LipmPush-v0"
