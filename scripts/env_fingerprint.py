"""Print a hash of LipmPush-v0's trajectories, to check that a refactor changes nothing.

Twelve seeded episodes, zero actions in the even ones and uniform random actions (numpy seed 0)
in the odd ones; the SHA-256 covers every observation and reward bit for bit. Run it before and
after a change that should leave the environment as it is (a speed-up, a cleanup): any
difference, even in the last bit of one float, changes the hash, and the shipped policy was
trained on the environment as it was. A changed hash is not a bug in itself (the closed loop
amplifies rounding differences), but then the policy should be retrained and re-evaluated.

    python scripts/env_fingerprint.py [--episodes 12]
"""

from __future__ import annotations

import argparse
import hashlib

import gymnasium as gym
import numpy as np

import lipm_push_env  # noqa: F401  (registers LipmPush-v0)


def fingerprint(episodes: int = 12) -> str:
    env = gym.make("LipmPush-v0")
    digest = hashlib.sha256()
    rng = np.random.default_rng(0)
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        digest.update(obs.tobytes())
        done = False
        while not done:
            if episode % 2 == 0:
                action = np.zeros(2, np.float32)
            else:
                action = rng.uniform(-1.0, 1.0, 2).astype(np.float32)
            obs, reward, terminated, truncated, _ = env.step(action)
            digest.update(obs.tobytes())
            digest.update(np.float64(reward).tobytes())
            done = terminated or truncated
    env.close()
    return digest.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=12, help="seeded episodes (default 12)")
    print(fingerprint(parser.parse_args().episodes))


if __name__ == "__main__":
    main()
