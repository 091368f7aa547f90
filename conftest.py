"""Test-session setup shared by the tests and the doctests of the packages."""

import os

# Headless: plots on Agg, MuJoCo's offscreen renderer on EGL (before MuJoCo is imported).
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")
