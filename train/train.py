"""Train the residual PPO agent; the same options as ``lipm-push train``.

    python train/train.py --env-id LipmPush-v0 --out runs/NAME --seed 0
    python train/train.py --env-id LipmPush-v0 --out runs/NAME --seed 0 --timesteps 400000 --resume

The logic lives in :mod:`lipm_push_env.experiments.training`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from lipm_push_env.experiments import training


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    training.add_arguments(parser)
    return training.run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
