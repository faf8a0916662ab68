"""The command line: every subcommand is listed, and listing them imports none of their modules."""

from __future__ import annotations

import subprocess
import sys

from lipm_push_env import cli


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
