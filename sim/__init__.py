"""MuJoCo gearset world, mink skills, relations from geometry, disturbances.

Importing ``sim`` chooses headless EGL rendering for MuJoCo unless ``MUJOCO_GL`` is already set:
MuJoCo reads it once, at its first import, which every ``sim`` module triggers.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
