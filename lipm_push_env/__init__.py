"""Contact-aware humanoid stopping with arm force (LIPM push controller, MuJoCo biped, Gymnasium env)."""

__version__ = "0.1.0"
