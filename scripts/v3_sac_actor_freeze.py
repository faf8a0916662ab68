"""Why SAC loses the base controller on v3: the same SAC run (``hyperparams/sac.yaml``'s v3
entry, one seed) with its actor frozen for the first N env steps and without, and the success of
its training episodes in windows of env steps.

    python scripts/v3_sac_actor_freeze.py [--freeze-steps 0 20000] [--timesteps 40000] [--seed 0]
        [--window 2000] [--out-dir runs/v3-sac-actor-freeze]

While the actor is frozen (its parameters take no gradient) SAC plays its initial policy, the
analytic controller (the zeroed mean) with the entry's exploration noise, and trains its critics
and entropy coefficient on that play only: a critic burn-in. If the training episodes keep the
base controller's success while the actor is frozen and lose it within a few thousand steps of its
updates, the critic's action gradient is what leads the actor away. Each setting trains into
``OUT/freeze-<N>`` (``lipm-push train``'s artefacts plus ``episodes.csv``: every finished training
episode's end step and success) and the script prints one Markdown table over all settings.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import torch
from stable_baselines3.common.callbacks import BaseCallback

from lipm_push_env.envs.registration import ENV_ID_V3
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATHS, load_config
from lipm_push_env.experiments.training import train

EPISODES_FILE = "episodes.csv"


class FreezeActor(BaseCallback):
    """Keeps SAC's actor out of the updates until ``steps`` env steps have passed, and records every
    training episode's end (env step, success) from the Monitor's ``is_success``.

    ``initial`` and ``at_release`` are copies of the actor's parameters as training starts and as
    the freeze ends (None until it does)."""

    def __init__(self, steps: int):
        super().__init__()
        if steps < 0:
            raise ValueError(f"steps must be >= 0, got {steps}")
        self.steps = steps
        self.episodes: list[tuple[int, bool]] = []
        self.initial: list[torch.Tensor] | None = None
        self.at_release: list[torch.Tensor] | None = None

    def _actor_parameters(self) -> list[torch.nn.Parameter]:
        return list(self.model.policy.actor.parameters())

    def _release(self) -> None:
        self.at_release = [p.detach().clone() for p in self._actor_parameters()]
        for parameter in self._actor_parameters():
            parameter.requires_grad_(True)

    def _on_training_start(self) -> None:
        self.initial = [p.detach().clone() for p in self._actor_parameters()]
        if self.model.num_timesteps < self.steps:
            for parameter in self._actor_parameters():
                parameter.requires_grad_(False)
        else:
            self._release()

    def _on_step(self) -> bool:
        if self.at_release is None and self.num_timesteps >= self.steps:
            self._release()
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.episodes.append((self.num_timesteps, bool(info.get("is_success", False))))
        return True


def windows(episodes: list[tuple[int, bool]], width: int, total: int) -> list[tuple[int, int, int, int]]:
    """(first step, last step, episodes ended, successes) of each window of ``width`` env steps."""
    rows = []
    for start in range(0, total, width):
        ended = [success for step, success in episodes if start < step <= start + width]
        rows.append((start, min(start + width, total), len(ended), sum(ended)))
    return rows


def run(freeze_steps: int, timesteps: int, seed: int, out_dir: Path, quick: bool = False) -> FreezeActor:
    """One SAC run of v3's entry with the actor frozen for ``freeze_steps``; its episodes written."""
    config = load_config(DEFAULT_CONFIG_PATHS["sac"], ENV_ID_V3, "sac", n_timesteps=timesteps, checkpoint_freq=timesteps)
    freeze = FreezeActor(freeze_steps)
    train(config, out_dir, seed, quick=quick, progress=False, callbacks=[freeze])
    with (out_dir / EPISODES_FILE).open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["end_step", "is_success"])
        writer.writerows(freeze.episodes)
    return freeze


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--freeze-steps", type=int, nargs="+", default=[0, 20000], help="env steps the actor stays frozen, one run each (default %(default)s)")
    parser.add_argument("--timesteps", type=int, default=40000, help="env steps per run (default %(default)s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--window", type=int, default=2000, help="env steps per row of the table (default %(default)s)")
    parser.add_argument("--out-dir", type=Path, default=Path("runs/v3-sac-actor-freeze"))
    parser.add_argument("--quick", action="store_true", help="lipm-push train's --quick settings (a smoke run)")
    args = parser.parse_args(argv)
    if args.window <= 0:
        parser.error(f"--window must be positive, got {args.window}")
    tables = {}
    for steps in args.freeze_steps:
        freeze = run(steps, args.timesteps, args.seed, args.out_dir / f"freeze-{steps}", args.quick)
        total = freeze.num_timesteps
        tables[steps] = windows(freeze.episodes, args.window, total)
    print("| env steps | " + " | ".join(f"actor frozen for {s}: success (episodes)" for s in tables) + " |")
    print("| --- |" + " --- |" * len(tables))
    for i in range(max(len(rows) for rows in tables.values())):
        cells = []
        for steps, rows in tables.items():
            if i >= len(rows):
                cells.append("")
                continue
            start, end, ended, successes = rows[i]
            mark = " (frozen)" if end <= steps else ""
            cells.append(f"{successes / ended:.2f} ({ended}){mark}" if ended else f"- (0){mark}")
        first = next(rows[i] for rows in tables.values() if i < len(rows))
        print(f"| {first[0]}-{first[1]} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
