"""Names that vulture cannot see being used: ``make lint`` runs vulture (``--min-confidence 80``) with
this file. Each entry is used by a framework, not by our code; add one only with its reason."""

# Prefect's cache-policy protocol, ``CachePolicy.compute_key(task_ctx, inputs, flow_parameters, **kwargs)``,
# names this argument (tasks/code_sources.py, tasks/spec_contents.py).
flow_parameters  # noqa: B018, F821

# A stage-task argument that only Prefect's cache key reads: the media file's content (tasks/transcribe.py).
media_sha256  # noqa: B018, F821
