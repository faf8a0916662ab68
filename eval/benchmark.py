"""Speed of LipmPush-v0: the same options as ``lipm-push bench``.

    python eval/benchmark.py                 # 20 zero-action episodes on one core
    python eval/benchmark.py --episodes 50 --json out/bench.json

Prints env steps per second, the real-time factor of env.step, the raw mujoco.mj_step rate of
the same model over the same substeps, their ratio and a profile of where env.step's time goes,
against the targets (real-time factor >= 80, env.step <= 2x its raw physics). The logic lives in
:mod:`lipm_push_env.benchmark`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from lipm_push_env import benchmark


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    benchmark.add_arguments(parser)
    return benchmark.run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
