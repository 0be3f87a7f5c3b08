"""Prefect flows: the pipelines, their review points, reruns and the scheduled inbox."""
