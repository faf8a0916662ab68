"""Print a hash of LipmPush-v0's trajectories, to check that a refactor changes nothing.

Twelve seeded episodes, zero actions in the even ones and uniform random actions (numpy seed 0)
in the odd ones; the SHA-256 covers every observation and reward bit for bit. Run it before and
after a change that should leave the environment as it is (a speed-up, a cleanup): any
difference, even in the last bit of one float, changes the hash, and the shipped policy was
trained on the environment as it was. A changed hash is not a bug in itself (the closed loop
amplifies rounding differences), but then the policy should be retrained and re-evaluated.

    python scripts/env_fingerprint.py [--episodes 12] [--check] [--env-id LipmPush-v1]

``--env-id LipmPush-v1`` hashes v1's episodes the same way (no hash is recorded for it: v1 may
change; compare before and after a change that should not change it).

The hash also depends on MuJoCo's release (4.1.0 changed contact arithmetic in the last bits)
and on the CPU: with the same code and packages, an Intel Xeon and an AMD EPYC without AVX-512
(numpy ``X86_V3``) hash v0 differently (most likely numpy's AVX-512 float64 kernels for exp,
sinh, cosh and the like, which differ from libm's in the last bit; a failed check names the
CPU's numpy dispatch level). :data:`KNOWN` holds, for each release, the 12-episode hash of the
frozen v0 on each CPU kind it was checked on; ``--check`` exits 0 when the hash is one of the
installed release's, 1 when it is none of them (or other than 12 episodes are hashed), 2 when
no hash is recorded for the release.
"""

from __future__ import annotations

import argparse
import hashlib
import sys

import mujoco
import numpy as np

from lipm_push_env.experiments.benchmark import numpy_dispatch_level
from lipm_push_env.envs.registration import make


_XEON_AVX512 = "Intel Xeon (2 cores, KVM), where the shipped policies were trained"
_EPYC_AVX2 = "AMD EPYC (2 cores, KVM), numpy X86_V3: AVX2, no AVX-512"

KNOWN = {
    "4.0.0": {
        "8174485f150cc0acb4610c0d6aea74f26cb6bc3b409a400d5a01b34c00eb4c11": _XEON_AVX512,
        "3fb931440b3de1cf5092b75a0bc2e8352c221c93deb789c82bbec7689c72994f": _EPYC_AVX2,
    },
    "4.0.1": {
        "8174485f150cc0acb4610c0d6aea74f26cb6bc3b409a400d5a01b34c00eb4c11": _XEON_AVX512,
        "3fb931440b3de1cf5092b75a0bc2e8352c221c93deb789c82bbec7689c72994f": _EPYC_AVX2,
    },
    "4.1.0": {
        "50127b0c1b4324832e0d5368ff1c93ba867c6ccc2b1ce0ad507aad26e4482da5": _XEON_AVX512,
        "b6fa8c7793c7d914acd5eabfd1c9b1e6a8a2a03bbd1b90a440e7531b792a83dd": _EPYC_AVX2,
    },
}
"""MuJoCo release -> {the frozen LipmPush-v0's 12-episode hash: the CPU kind it was recorded on}."""


def fingerprint(episodes: int = 12, env_id: str = "LipmPush-v0") -> str:
    env = make(env_id)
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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=12, help="seeded episodes (default 12)")
    parser.add_argument("--check", action="store_true", help="compare with the hash recorded for this MuJoCo release (v0 only)")
    parser.add_argument("--env-id", default="LipmPush-v0", choices=("LipmPush-v0", "LipmPush-v1"), help="the env to hash")
    args = parser.parse_args()
    if args.check and args.env_id != "LipmPush-v0":
        parser.error("--check compares LipmPush-v0's hash only (none is recorded for v1)")
    digest = fingerprint(args.episodes, args.env_id)
    print(digest)
    if not args.check:
        return 0
    expected = KNOWN.get(mujoco.__version__)
    if expected is None:
        print(f"no hash recorded for MuJoCo {mujoco.__version__} (known: {sorted(KNOWN)})", file=sys.stderr)
        return 2
    if args.episodes != 12 or digest not in expected:
        recorded = "; ".join(f"{value} on {cpu}" for value, cpu in expected.items())
        print(
            f"LipmPush-v0 changed: MuJoCo {mujoco.__version__} recorded {recorded} "
            f"(this CPU: numpy {numpy_dispatch_level()})",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
