"""MJCF model files of the biped, shipped inside the wheel as ``lipm_push_env.assets``."""
