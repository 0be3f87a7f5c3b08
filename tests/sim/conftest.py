"""Shared MuJoCo worlds for the sim tests: each is built once per module that asks for it."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
