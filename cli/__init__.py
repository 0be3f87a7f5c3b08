"""CLI command groups. Each module exposes ``register(subparsers)``; ``cli.main`` lists them explicitly.

Command modules stay light at import (no prefect, torch, mujoco): handlers import what they need.
"""
