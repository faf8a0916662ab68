"""How exploration noise alone changes LipmPush-v1's outcomes: the analytic controller (zero mean
action) with Gaussian noise on the action at every step, as PPO's rollouts play it.

    python eval/noise_sensitivity.py [--episodes 120] [--stds 0 0.01 0.03 0.1] [--entry both|k_arm|l_stop]

The same training scenarios (the constant grid's set and seeds) once per noise level; prints the
successes by obstacle kind. The logic is :func:`lipm_push_env.experiments.oracle.noisy_analytic_successes`.
"""

from __future__ import annotations

import argparse

from lipm_push_env.experiments.oracle import NOISE_ENTRIES, noisy_analytic_successes


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=120, help="training scenarios (default %(default)s)")
    parser.add_argument("--stds", type=float, nargs="+", default=[0.0, 0.01, 0.03, 0.1], help="noise levels")
    parser.add_argument("--entry", choices=tuple(NOISE_ENTRIES), default="both", help="which action entries get noise")
    args = parser.parse_args()
    for std in args.stds:
        try:
            counts = noisy_analytic_successes(std, args.entry, args.episodes)
        except ValueError as error:
            raise SystemExit(f"noise_sensitivity: {error}") from None
        kinds = ", ".join(f"{kind} {won}/{n}" for kind, (won, n) in counts.items())
        print(f"std {std:<6g} ({args.entry}): {sum(w for w, _ in counts.values())}/{args.episodes} successes; {kinds}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
