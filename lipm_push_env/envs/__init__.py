"""The Gymnasium environment: the env class, its registered versions, the scenarios it draws and
the outcome rules it judges by.

:class:`~lipm_push_env.envs.env.LipmPushEnv` is one class for every version;
:mod:`~lipm_push_env.envs.registration` registers the ids (without importing MuJoCo);
:mod:`~lipm_push_env.envs.scenarios` draws and pins the obstacle of an episode;
:mod:`~lipm_push_env.envs.outcomes` holds the outcome and success rules. It imports the layers
below it (:mod:`~lipm_push_env.core` to :mod:`~lipm_push_env.sim`), never
:mod:`~lipm_push_env.experiments`. Importing this subpackage imports nothing else: the env loads
MuJoCo only when its module is imported.
"""
