# The package's hyperparams/ppo.yaml with one change: LipmPush-v3's contact-threshold entry
# explored with a std of 0.5 (log_std -0.7) in place of 0.1 (-2.3), as the give-way entry is.
# PPO hyperparameters, one entry per Gymnasium env id, in rl-baselines3-zoo's syntax: `python -m
# rl_zoo3.train --algo ppo --env LipmPush-v1 --gym-packages lipm_push_env -conf <this file>` trains
# from it as is, and `lipm-push train` reads it (lipm_push_env.experiments.train_config.load_config) without
# evaluating anything: the strings zoo evals (policy_kwargs, normalize) may hold only literals,
# dict(...) and the names nn.Tanh, nn.ReLU, nn.ELU, nn.LeakyReLU; `callback` may name only
# lipm_push_env.experiments.training.ZeroInitActionHead (the untrained policy's mean action is exactly 0), with
# one keyword argument in zoo's {name: {keyword: value}} form, log_std: the initial log standard
# deviation of each action entry, in place of log_std_init's one value.
# Other keys: n_envs, n_timesteps, policy, env_kwargs and PPO's arguments (use_sde and
# sde_sample_freq among them: gSDE, where each log_std entry is the std at features of unit RMS); a missing key takes
# stable-baselines3's default, an unknown one is an error. Floats need a dot (YAML 1.1 reads 3e-4 as
# text). The vector env and checkpoints are the command line's (--vec-env; --checkpoint-freq, zoo's
# --save-freq).

# The residual agent: a zero action is exactly the analytic controller, so the policy starts there
# (ZeroInitActionHead) and explores little around it (std exp(-1.6) ~= 0.2 of the action range's
# half width), so exploration does not undo the base controller. n_envs (and the dummy vec env, the
# default): measured with train/bench_vec_env.py --env-id LipmPush-v0 on this 2-core machine (two
# noisy rollouts each, 10 Hz env over 50 Hz control): DummyVecEnv 347/498/394 fps with 1/2/4 envs,
# SubprocVecEnv 369/322/337. n_timesteps: 400k 10 Hz steps (~11 h simulated) reach 98% rollout
# success; 16 min here.
LipmPush-v0: &lipm_push
  n_envs: 2
  n_timesteps: 400000
  policy: MlpPolicy
  learning_rate: 3.0e-4
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.6, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  normalize: true
  env_kwargs: {}
  callback: lipm_push_env.experiments.training.ZeroInitActionHead

# v1: v0's hyperparameters (YAML's merge key: every key of the entry above, then these) but less
# exploration noise: on v1 a new action re-plans the step in progress, and the task is sharp in
# l_stop (a constant a1 of -0.25, 1.25 cm shorter steps, cut success from 78% to 16% on training
# seeds, results/v1-constant). k_arm's scale (a0) explores with std exp(-2.3) ~= 0.1; the l_stop
# shift (a1) with std exp(-4.6) ~= 0.01, set per entry by the callback: at std 0.1 the l_stop
# jitter alone (5 mm a step) stalls the viscous boxes' walk-ons (16/30 -> 1/30 on training seeds,
# eval/noise_sensitivity.py), so PPO never saw one succeed and learned to stop in front of them
# (results/v1-study, std 0.1 on both: viscous 24/100); std 0.03 found no board correction and lost
# viscous walk-ons on one of two seeds (results/v1-lstop-std-0.03). n_timesteps: lipm-push study's budget per
# run, ~13 min per run here.
LipmPush-v1:
  <<: *lipm_push
  n_timesteps: 400000
  policy_kwargs: "dict(log_std_init=-2.3, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-2.3, -4.6]

# v2: v1's hyperparameters and noise on k_arm's scale and the l_stop shift; the two decision
# entries (the give-way and contact thresholds' scales, in log units of 8 and 4) explore with std
# exp(-0.7) ~= 0.5 and exp(-2.3) ~= 0.1. The give-way entry explores wide: at std 0.2 (log -1.6,
# results/v2-residual-check/ppo-first-check.yaml) PPO settled at +0.1..+0.4 where the best constant
# has +1 and reached 87-89% in 400k or 1M steps; at std 0.5 five seeds reached 91.2-95.2%
# (results/v2-residual-check). The shipped v2 residual is this entry's median seed.
LipmPush-v2:
  <<: *lipm_push
  n_timesteps: 400000
  policy_kwargs: "dict(log_std_init=-2.3, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-2.3, -4.6, -0.7, -2.3]

# v3: v2's entry as it stands (its action is v2's four entries). Five seeds on v3's evaluation set
# reached 87.5-91.5% (mean 90.0%; the best fixed rule 88.5%, the analytic controller 80.2%;
# results/v3-study); the validation success is 0.87-0.96 from the first checkpoint (51k steps) on.
# The same entry with frame_stack: 8 (the study's memory learner) reached 84.5-86.8% on two seeds.
# The shipped v3 residual is this entry's median seed.
LipmPush-v3:
  <<: *lipm_push
  n_timesteps: 400000
  policy_kwargs: "dict(log_std_init=-2.3, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-2.3, -4.6, -0.7, -0.7]

# A cheap standard env for the tests and the pipeline's smoke runs (rl-zoo's Pendulum-v1 entry,
# with the residual-style initialisation of the entries above).
Pendulum-v1:
  n_envs: 4
  n_timesteps: 100000
  policy: MlpPolicy
  learning_rate: 1.0e-3
  n_steps: 1024
  batch_size: 64
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.0, net_arch=[64, 64], activation_fn=nn.Tanh)"
  normalize: true
  env_kwargs: {}
  callback: lipm_push_env.experiments.training.ZeroInitActionHead
