"""Contact-aware humanoid stopping with arm force (LIPM push controller, MuJoCo biped, Gymnasium env).

Importing the package registers the Gymnasium environment ``LipmPush-v0``
(:class:`lipm_push_env.env.LipmPushEnv`); ``gymnasium.make("lipm_push_env:LipmPush-v0")`` imports
it first, so it needs no import of its own.
"""

from .registration import register

__version__ = "0.1.0"

register()
