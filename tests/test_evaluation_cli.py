"""The evaluation's command line: its options and the scenario ranges they describe."""

from __future__ import annotations

import argparse

from lipm_push_env.experiments import evaluation_cli
from lipm_push_env.envs.scenarios import ScenarioRanges


def test_command_line_options_build_the_ranges():
    parser = argparse.ArgumentParser()
    evaluation_cli.add_arguments(parser)
    args = parser.parse_args(["--kinds", "wall", "viscous", "--mass-kg", "2", "30", "--contact-phase", "0.5", "1"])
    ranges = evaluation_cli.ranges_from_args(args)
    assert ranges.kind_weights == {
        "wall": 1.0, "sliding": 0.0, "viscous": 1.0, "board": 0.0, "door": 0.0, "person": 0.0, "sticking_box": 0.0, "padded_wall": 0.0,
    }
    default = evaluation_cli.ranges_from_args(parser.parse_args([]))
    assert [k for k, w in default.kind_weights.items() if w] == ["wall", "sliding", "viscous"]
    boards = evaluation_cli.ranges_from_args(parser.parse_args([]), ScenarioRanges(board_weight=1.0))
    assert boards.kind_weights["board"] == 1.0
    assert ranges.mass_range_kg == (2.0, 30.0) and ranges.contact_phase_range == (0.5, 1.0)
    assert ranges.friction_range == ScenarioRanges().friction_range
    assert args.policies == ["analytic", "residual", "no_arm"]
