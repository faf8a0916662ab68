# The residual on v2's best constant: PPO as in the package's v2 entry, the controller's give-way
# threshold set to the best constant's (5 mm x 8 = 40 mm: lipm-push tune --baseline constant), so
# that a zero action plays exactly the constant (0, 0, +1, 0) and the residual corrects it. The
# push group replaces the registered one whole: v2's four settings and the threshold.
LipmPush-v2:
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
  policy_kwargs: "dict(log_std_init=-2.3, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  normalize: true
  env_kwargs:
    push: {tare: true, noise_sigmas: 4.0, persistence_updates: 2, walk_on_from_stop: true, obstacle_motion_threshold_m: 0.04}
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-2.3, -4.6, -1.6, -2.3]
