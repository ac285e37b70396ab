"""Stand-in for mujoco_py: rlkit/envs/wrappers.py imports it for wrappers of MuJoCo environments, which the point robot does not use."""
