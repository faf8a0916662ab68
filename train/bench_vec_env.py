"""PPO training throughput (collection and updates, env steps per second) with DummyVecEnv and
SubprocVecEnv for a few n_envs: the measurement that sets ``vec_env`` and ``n_envs`` in
lipm_push_env/hyperparams/ppo.yaml.

    python train/bench_vec_env.py --env-id LipmPush-v0
    python train/bench_vec_env.py --env-id Walker2d-v5 --n-envs 1 2 4 8

Hyperparameters come from the env's entry in the config; an env without one gets
stable-baselines3's PPO defaults. Each figure is timed over ``--rollouts`` whole rollouts after
an untimed one (process start-up excluded), with one torch thread as in training.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import yaml

from lipm_push_env.experiments import train_config

from lipm_push_env.experiments import training


def base_config(config_path: Path, env_id: str, n_steps: int | None) -> train_config.TrainConfig:
    entries = yaml.safe_load(config_path.read_text(encoding="utf-8")) if config_path.is_file() else None
    if isinstance(entries, dict) and env_id in entries:
        config = train_config.load_config(config_path, env_id)
    else:
        print(f"{env_id}: no entry in {config_path}; stable-baselines3's PPO defaults")
        config = train_config.TrainConfig(env_id=env_id)
    return config if n_steps is None else config.replace(n_steps=n_steps)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env-id", default="LipmPush-v0")
    parser.add_argument("--config", type=Path, default=train_config.DEFAULT_CONFIG_PATH)
    parser.add_argument("--n-envs", type=int, nargs="+", default=[1, 2, 4, 8])
    parser.add_argument("--vec-env", nargs="+", choices=tuple(train_config.VEC_ENVS), default=list(train_config.VEC_ENVS))
    parser.add_argument("--n-steps", type=int, help="override the config's n_steps (steps per env per rollout)")
    parser.add_argument("--rollouts", type=int, default=2, help="timed rollouts per figure (default 2)")
    args = parser.parse_args(argv)

    config = base_config(args.config, args.env_id, args.n_steps)
    machine = training.machine_info()
    print(f"{args.env_id}: n_steps {config.n_steps}, batch {config.batch_size}, {config.n_epochs} epochs, "
          f"net {list(config.net_arch_pi)}; {machine['cpu']} x {machine['cpu_count']}")
    print(f"{'n_envs':>6}  " + "  ".join(f"{kind + ' fps':>12}" for kind in args.vec_env))
    for n_envs in args.n_envs:
        sized = config.replace(n_envs=n_envs, batch_size=min(config.batch_size, config.n_steps * n_envs))
        fps = [training.throughput_fps(sized.replace(vec_env=kind), rollouts=args.rollouts) for kind in args.vec_env]
        print(f"{n_envs:>6}  " + "  ".join(f"{value:>12.0f}" for value in fps), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
