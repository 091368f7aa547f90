"""Test-session setup shared by the tests and the doctests of the packages."""

import os

# Headless: plots on Agg, MuJoCo's offscreen renderer on EGL (before MuJoCo is imported).
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")

# One hypothesis profile for the whole suite: no per-example deadline (a loaded CI machine
# runs examples slower than a laptop, which says nothing about correctness).
try:
    from hypothesis import settings
except ImportError:  # pragma: no cover - hypothesis is a dependency
    pass
else:
    settings.register_profile("bimanual", deadline=None)
    settings.load_profile("bimanual")
