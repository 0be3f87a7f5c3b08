"""Shipped YAML specs and the one loader that turns them into schemas."""

from specs.loader import (
    SPECS_ROOT,
    SpecError,
    check_files,
    load,
    load_assembly,
    load_disturbance,
    load_domain,
    load_pipeline,
    load_scene,
    shipped_files,
)

__all__ = [
    "SPECS_ROOT",
    "SpecError",
    "check_files",
    "load",
    "load_assembly",
    "load_disturbance",
    "load_domain",
    "load_pipeline",
    "load_scene",
    "shipped_files",
]
