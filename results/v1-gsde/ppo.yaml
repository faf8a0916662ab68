# The gSDE pilot's settings: LipmPush-v1's entry of lipm_push_env/hyperparams/ppo.yaml with gSDE
# (a new noise matrix every 64 steps, std 0.5 on both entries at features of unit RMS: each action's
# column of the (64 features x 2 actions) log-std matrix starts at log(0.5 / 8)). The pilot itself
# was run by a script that built the same model by hand (see README.md); this file gives its
# settings to `lipm-push train --config results/v1-gsde/ppo.yaml --env-id LipmPush-v1`.
LipmPush-v1:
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
  use_sde: true
  sde_sample_freq: 64
  policy_kwargs: "dict(log_std_init=-0.7, net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=True)"
  normalize: true
  env_kwargs: {}
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-0.693, -0.693]
