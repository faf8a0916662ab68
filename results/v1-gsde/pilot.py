"""Pilot: PPO on LipmPush-v1's residual with generalized state-dependent exploration (gSDE).

Hypothesis: white noise on the l_stop shift jitters every push-through step and stalls the viscous
boxes' walk-ons (results/v1-study), while the board correction is a consistent, larger shift that
std 0.01 (shipped) and 0.03 (results/v1-lstop-std-0.03) do not reach. gSDE's noise is a linear
function of the policy's features with a noise matrix drawn every ``--sde-sample-freq`` steps:
smooth within an episode, so it can explore a larger shift without the jitter.

Everything else is v1's entry of lipm_push_env/hyperparams/ppo.yaml (network, PPO arguments,
VecNormalize, the zeroed action head); the package's config does not take ``use_sde`` (yet), so this
script builds the model itself. gSDE's log-std is a (features, actions) matrix: each action's
column is set to ``log(std / sqrt(features))``, so the action's std is ``std`` times the RMS of the
features (tanh features: at most 1); the script prints the std measured on the first rollout.

    python results/v1-gsde/pilot.py --out runs/v1-gsde-s0 --seed 0 [--std 0.1 0.1] [--sde-sample-freq 64]

Writes model.zip, vecnormalize.pkl and run.json (the package's config record with the gSDE
settings beside it), so ``lipm-push eval --model-dir`` plays the result.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CheckpointCallback

from lipm_push_env.envs.registration import ENV_ID_V1
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATH, PPO_ARGS, load_config
from lipm_push_env.experiments.training import TORCH_THREADS, build_vec_env, machine_info


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--std", type=float, nargs=2, default=[0.1, 0.1], help="target std of (k_arm scale, l_stop shift)")
    parser.add_argument("--sde-sample-freq", type=int, default=64)
    parser.add_argument("--timesteps", type=int, default=400_000)
    args = parser.parse_args()
    if min(args.std) <= 0:
        parser.error("--std must be > 0")
    torch.set_num_threads(TORCH_THREADS)
    config = load_config(DEFAULT_CONFIG_PATH, ENV_ID_V1)
    args.out.mkdir(parents=True, exist_ok=False)
    env = build_vec_env(config, args.seed)
    model = PPO(
        config.policy, env, policy_kwargs=config.policy_kwargs(), seed=args.seed, device="cpu",
        use_sde=True, sde_sample_freq=args.sde_sample_freq, tensorboard_log=str(args.out / "tb"),
        **{name: getattr(config, name) for name in PPO_ARGS},
    )
    policy = model.policy
    features = policy.log_std.shape[0]
    with torch.no_grad():
        policy.action_net.weight.zero_()
        policy.action_net.bias.zero_()
        for column, std in enumerate(args.std):
            policy.log_std[:, column] = math.log(std / math.sqrt(features))
        policy.reset_noise(env.num_envs)
        obs = torch.as_tensor(env.reset(), dtype=torch.float32)
        measured = policy.get_distribution(obs).distribution.stddev.mean(0).tolist()
    print(f"gSDE: {features} features; action std at the start {measured} (target at unit features {args.std})", flush=True)
    started = time.perf_counter()
    model.learn(
        args.timesteps,
        callback=CheckpointCallback(100_000 // env.num_envs, str(args.out / "checkpoints"), "ppo", save_vecnormalize=True),
        progress_bar=False,
    )
    model.save(args.out / "model.zip")
    env.save(str(args.out / "vecnormalize.pkl"))
    record = {
        "env_id": ENV_ID_V1, "seed": args.seed, "config": config.as_json(), "total_timesteps": model.num_timesteps,
        "wall_time_s": round(time.perf_counter() - started, 1), "finished": True,
        "gsde": {"std": args.std, "sde_sample_freq": args.sde_sample_freq, "start_std": measured},
        "machine": machine_info(),
    }
    (args.out / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
