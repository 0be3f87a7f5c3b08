"""CLI command groups. Each module exposes ``register(subparsers)``; ``flows.cli`` lists them explicitly.

Command modules stay light at import (no prefect, torch, mujoco): handlers import what they need.
"""
