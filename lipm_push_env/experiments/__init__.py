"""The lab around the environment: evaluation, statistics and reports, training and studies,
baselines and sweeps, the paper's reproduction and the demos; each ``lipm-push`` subcommand's
``add_arguments`` and ``run`` live here.

- evaluation: :mod:`~.episodes` (the policies and ``lipm-push eval``), :mod:`~.evaluation` (the
  seeded runner), :mod:`~.results` (one episode's record), :mod:`~.stats` (rates, intervals,
  verdict), :mod:`~.report` and :mod:`~.evaluation_cli` (its report and command line);
- learning: :mod:`~.train_config` (the PPO config and its YAML rules), :mod:`~.training` (training,
  checkpoints, resume, loading a policy), :mod:`~.study` with :mod:`~.study_stats` and
  :mod:`~.study_report` (seeds, learning curves, rliable statistics);
- baselines and sweeps: :mod:`~.constant` (the best constant action), :mod:`~.oracle` (what knowing
  the obstacle is worth), :mod:`~.robustness` (one perturbation at a time);
- the paper and the robot: :mod:`~.paper_check`, :mod:`~.reproduce` (section 5's experiment),
  :mod:`~.walking` (walking on flat ground), :mod:`~.benchmark` (speed), :mod:`~.plotting`.

It may import every layer below; nothing below imports it.
"""
