# LipmPush-v1's entry of lipm_push_env/hyperparams/ppo.yaml with gSDE (as results/v1-gsde/ppo.yaml:
# a new noise matrix every 64 steps, std 0.5 on both entries at features of unit RMS) and a reward
# that ranks every failure of the task alike: a stall and a timeout cost as much as a collision
# (10; v1: stall 5, timeout 0), so stopping in front of a box that had to be pushed no longer pays
# more than trying to walk on.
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
  env_kwargs: {stall_penalty: 10.0, timeout_penalty: 10.0}
  callback:
    - lipm_push_env.experiments.training.ZeroInitActionHead:
        log_std: [-0.693, -0.693]
