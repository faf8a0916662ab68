"""Walk N steps on flat ground; the same options as ``lipm-push walk``.

    python eval/walk.py --steps 20 --out out/walk
    MUJOCO_GL=egl python eval/walk.py --steps 4 --out out/walk4 --video

Writes DIR/walk.json (steps_completed, fell, COG tracking and height RMS, smallest ZMP margin,
mean speed, simulated and wall time, control rate, timestep), DIR/cog.png, DIR/zmp.png,
DIR/joints.png and, with --video, DIR/walk.gif. The logic lives in :mod:`lipm_push_env.experiments.walking`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from lipm_push_env.experiments import walking


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    walking.add_arguments(parser)
    return walking.run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
