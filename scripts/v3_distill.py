"""v3's privileged teacher and its distilled student (lipm_push_env.experiments.distill), trained,
distilled and evaluated on the learning study's evaluation set.

    python scripts/v3_distill.py teacher  --out results/v3-distill/teacher [--seed 0] [--timesteps 400000] [--quick]
    python scripts/v3_distill.py student  --teacher results/v3-distill/teacher --out results/v3-distill/student [--seed 0]
    python scripts/v3_distill.py evaluate --teacher results/v3-distill/teacher --student results/v3-distill/student
        --out results/v3-distill/evaluation [--workers 1]

    python scripts/v3_distill.py table    [--root results/v3-distill] [--study results/v3-study]

``teacher`` trains the residual PPO of ``hyperparams/ppo.yaml``'s v3 entry on the observation with
the privileged entries (resumes from the folder's latest checkpoint where it has one);
``student`` runs DAgger into a ``lipm-push train``-style folder; ``evaluate`` plays both (policy
names ``teacher`` and ``student``) on the 400 scenarios of ``lipm-push study``'s evaluation set,
the same episodes ``results/v3-study`` holds for every learner and baseline, so ``lipm-push
paired`` compares them scenario by scenario; ``table`` prints that comparison for every seed
folder ``sN`` of ``--root`` with an evaluation: each teacher and student paired with the best
fixed rule (``identify_excite``), beside the study's shipped residual seed and the privileged rules.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from lipm_push_env.envs.registration import ENV_ID_V3
from lipm_push_env.experiments import paired
from lipm_push_env.experiments.distill import DistillConfig, PrivilegedObservation, distill
from lipm_push_env.experiments.episodes import policy_identities, run_episode
from lipm_push_env.experiments.evaluation import EVAL_SEED_BASE, run_evaluation
from lipm_push_env.experiments.models import CHECKPOINT_DIR, RUN_FILE
from lipm_push_env.experiments.study import StudyConfig, evaluation_set
from lipm_push_env.experiments.train_config import DEFAULT_CONFIG_PATHS, load_config
from lipm_push_env.experiments.training import latest_checkpoint, train

CHECKPOINT_FREQ = 50_000
BEST_FIXED = "identify_excite"
"""v3's best fixed rule on the evaluation set (results/v3-study)."""


def comparison(root: Path, study: Path) -> str:
    """The Markdown table of ``table`` (see the module docstring)."""
    baselines = study / "residual" / "baselines" / "evaluation"
    seeds = sorted((p for p in root.glob("s*") if (p / "evaluation" / "episodes.jsonl").is_file()), key=lambda p: int(p.name[1:]))
    if not seeds:
        raise SystemExit(f"no seed folder of {root} has an evaluation (sN/evaluation/episodes.jsonl)")
    runs = [f"{policy}-{p.name}={p / 'evaluation'}:{policy}" for p in seeds for policy in ("teacher", "student")]
    runs += [f"residual-s0 (shipped)={study / 'residual' / 'runs' / 'residual-s0' / 'final'}:residual",
             f"oracle={baselines}:oracle", f"privileged={baselines}:privileged"]
    return paired.table(f"{baselines}:{BEST_FIXED}", runs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    teacher = commands.add_parser("teacher", help="train the privileged teacher")
    teacher.add_argument("--out", type=Path, required=True)
    teacher.add_argument("--seed", type=int, default=0)
    teacher.add_argument("--timesteps", type=int, default=None, help="default: the v3 entry's n_timesteps")
    teacher.add_argument("--quick", action="store_true", help="lipm-push train's --quick settings (a smoke run)")
    student = commands.add_parser("student", help="distil the teacher into an observation-only student (DAgger)")
    student.add_argument("--teacher", type=Path, required=True)
    student.add_argument("--out", type=Path, required=True)
    student.add_argument("--seed", type=int, default=0)
    student.add_argument("--iterations", type=int, default=DistillConfig.iterations)
    student.add_argument("--episodes", type=int, default=DistillConfig.episodes_per_iteration, help="episodes per iteration")
    evaluate = commands.add_parser("evaluate", help="both on the study's evaluation set")
    evaluate.add_argument("--teacher", type=Path, required=True)
    evaluate.add_argument("--student", type=Path, required=True)
    evaluate.add_argument("--out", type=Path, required=True)
    evaluate.add_argument("--episodes", type=int, default=StudyConfig.eval_episodes)
    evaluate.add_argument("--workers", type=int, default=1)
    table = commands.add_parser("table", help="every seed's teacher and student paired with the best fixed rule")
    table.add_argument("--root", type=Path, default=Path("results/v3-distill"))
    table.add_argument("--study", type=Path, default=Path("results/v3-study"))
    args = parser.parse_args(argv)

    if args.command == "teacher":
        config = load_config(DEFAULT_CONFIG_PATHS["ppo"], ENV_ID_V3, n_timesteps=args.timesteps, checkpoint_freq=CHECKPOINT_FREQ)
        resume = (args.out / RUN_FILE).is_file() and latest_checkpoint(args.out / CHECKPOINT_DIR) is not None
        result = train(config, args.out, args.seed, resume=resume, quick=args.quick, progress=False, wrapper=PrivilegedObservation)
        print(f"teacher: {result.total_timesteps} steps in {result.wall_time_s:.0f} s -> {result.out_dir}")
    elif args.command == "student":
        record = distill(args.teacher, args.out, args.seed, DistillConfig(iterations=args.iterations, episodes_per_iteration=args.episodes))
        print(f"student: {record['rounds'][-1]['states']} states in {record['wall_time_s']:.0f} s -> {args.out}")
    elif args.command == "table":
        print(comparison(args.root, args.study))
    else:
        scenarios = evaluation_set(StudyConfig(env_id=ENV_ID_V3, eval_episodes=args.episodes))
        model_dirs = {"teacher": str(args.teacher), "student": str(args.student)}
        episode_fn = functools.partial(run_episode, env_id=ENV_ID_V3, model_dirs=model_dirs)
        results = run_evaluation(episode_fn, list(model_dirs), scenarios, args.out, workers=args.workers, n_examples=0,
                                 seed_base=EVAL_SEED_BASE, progress=False, policy_ids=policy_identities(list(model_dirs), ENV_ID_V3, model_dirs))
        for policy in model_dirs:
            mine = [r for r in results if r.policy == policy]
            print(f"{policy}: success {sum(r.is_success for r in mine) / len(mine):.1%} over {len(mine)} scenarios")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
