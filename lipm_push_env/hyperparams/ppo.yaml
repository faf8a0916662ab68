# PPO hyperparameters, one entry per Gymnasium env id (rl-baselines3-zoo style), read by
# lipm_push_env.train_config.load_config. Every key is optional (missing ones take the defaults of
# lipm_push_env.train_config.TrainConfig, which are stable-baselines3's PPO defaults); an unknown key
# is an error. Plain YAML only: numbers need a dot to be floats (3.0e-4, not 3e-4, which YAML 1.1
# reads as text), and activation functions are named from a short list, never evaluated.
#
#   n_envs, vec_env         parallel envs and their runner: dummy (one process) or subproc
#   n_timesteps             env steps to train for (PPO rounds up to whole rollouts)
#   checkpoint_freq         env steps between checkpoints (saved after the update that passes it)
#   zero_init_action        zero the action head, so the untrained policy's mean action is exactly 0
#   policy_kwargs           log_std_init, net_arch (a list, or {pi: [...], vf: [...]}),
#                           activation_fn (tanh, relu, elu, leaky_relu), ortho_init
#   normalize               VecNormalize: {obs: bool, reward: bool}
#   env_kwargs              passed to gymnasium.make

# The residual agent: a zero action is exactly the analytic controller, so the policy starts there
# (zero action head) and explores little around it (std exp(-1.6) ~= 0.2 of the action range's
# half width), so exploration does not undo the base controller. vec_env and n_envs: measured with
# train/bench_vec_env.py --env-id LipmPush-v0 on this 2-core machine (two noisy rollouts each, 10 Hz
# env over 50 Hz control): DummyVecEnv 347/498/394 fps with 1/2/4 envs, SubprocVecEnv 369/322/337.
# n_timesteps: 400k 10 Hz steps (~11 h simulated) reach 98% rollout success; 16 min here.
LipmPush-v0:
  n_envs: 2
  vec_env: dummy
  n_timesteps: 400000
  checkpoint_freq: 50000
  zero_init_action: true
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
  policy_kwargs:
    log_std_init: -1.6
    net_arch: {pi: [64, 64], vf: [64, 64]}
    activation_fn: tanh
    ortho_init: true
  normalize: {obs: true, reward: true}
  env_kwargs: {}

# LipmPush-v1: the residual agent of v0, on the v1 task.
LipmPush-v1:
  n_envs: 2
  vec_env: dummy
  n_timesteps: 400000
  checkpoint_freq: 50000
  zero_init_action: true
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
  policy_kwargs:
    log_std_init: -1.6
    net_arch: {pi: [64, 64], vf: [64, 64]}
    activation_fn: tanh
    ortho_init: true
  normalize: {obs: true, reward: true}
  env_kwargs: {}

# A cheap standard env for the tests and the pipeline's smoke runs (rl-zoo's Pendulum-v1 entry,
# with the residual-style initialisation of the entry above).
Pendulum-v1:
  n_envs: 4
  vec_env: dummy
  n_timesteps: 100000
  checkpoint_freq: 20000
  zero_init_action: true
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
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
    activation_fn: tanh
  normalize: {obs: true, reward: true}
  env_kwargs: {}
