# SAC hyperparameters, one entry per Gymnasium env id, in rl-baselines3-zoo's syntax: `python -m
# rl_zoo3.train --algo sac --env LipmPush-v3 --gym-packages lipm_push_env -conf <this file>` trains
# from it as is, and `lipm-push train --algo sac` reads it (lipm_push_env.experiments.train_config.load_config)
# with the rules of ppo.yaml's header. Keys: n_envs, n_timesteps, policy, env_kwargs, frame_stack,
# policy_kwargs (log_std_init, net_arch as a list or dict(pi=[...], qf=[...]), activation_fn),
# normalize, callback, and SAC's learning_rate, buffer_size, learning_starts, batch_size, tau, gamma,
# train_freq, gradient_steps, ent_coef, use_sde, sde_sample_freq; a missing key takes
# stable-baselines3's SAC default.

# v3, the off-policy learner of its study: the residual agent of ppo.yaml's v3 entry (the same
# networks' widths, VecNormalize, two envs) learnt by SAC, on the same wall-clock budget: SAC's
# update after every env step makes a step about twice PPO's cost here, so 200k SAC steps take the
# time of PPO's 400k (~27 min with two runs on the 2 cores). ZeroInitActionHead zeroes the
# actor's mean layer (the untrained policy's action is tanh(0) = 0, the analytic controller) and
# starts each entry's std (before the squashing) at ppo.yaml's v3 values, state-independent at first.
# learning_starts is one batch: before it SAC plays uniformly random actions, which on a residual
# would throw away the base controller. ent_coef learns from 0.1 towards SAC's target entropy (-4,
# about where those four stds put it).
LipmPush-v3:
  n_envs: 2
  n_timesteps: 200000
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 200000
  learning_starts: 256
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto_0.1
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[64, 64]), activation_fn=nn.Tanh)"
  normalize: true
  env_kwargs: {}
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-2.3, -4.6, -0.7, -2.3]

# A cheap standard env for the tests (rl-zoo's Pendulum-v1 SAC entry, shortened).
Pendulum-v1:
  n_envs: 1
  n_timesteps: 20000
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 20000
  learning_starts: 100
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[64, 64])"
  normalize: false
  env_kwargs: {}
  callback: lipm_push_env.experiments.training.ZeroInitActionHead
