"""Contact-aware humanoid stopping with arm force (LIPM push controller, MuJoCo biped, Gymnasium env).

Importing the package registers the Gymnasium environments ``LipmPush-v0`` (frozen) and
``LipmPush-v1`` (:class:`lipm_push_env.env.LipmPushEnv`, see :mod:`lipm_push_env.registration`);
``gymnasium.make("lipm_push_env:LipmPush-v1")`` imports it first, so it needs no import of its own.
"""

from .registration import register

__version__ = "0.1.0"

register()
