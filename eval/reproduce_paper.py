"""The paper's section-5 experiment in simulation; the same options as ``lipm-push reproduce``.

    python eval/reproduce_paper.py --out out/reproduce

Runs four cases (the wall, the paper's bending board as a plate on a spring, a light sliding
box, the wall without arm force) and writes DIR/results.json (one object per case, the board's
steady push beside the paper's and the wall's), DIR/results.md (the paper's numbers beside the
simulation's, the acceptance checks), DIR/experiment.json and PNG figures like the paper's
Figs. 7, 9, 10, 11 and 12. Exit status 1 when a check of the wall or board case fails. The logic
and the definitions of every figure live in :mod:`lipm_push_env.experiments.reproduce`.

    python eval/reproduce_paper.py --board-stiffness 1000   # a softer board
    python eval/reproduce_paper.py --touch-time 4.2         # the hand touches earlier in its step
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from lipm_push_env.experiments import reproduce


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    reproduce.add_arguments(parser)
    return reproduce.run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
