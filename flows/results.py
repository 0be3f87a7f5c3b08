"""Where a team's runs keep their stage results: a storage block on the Prefect server (an S3 bucket, a shared
folder …), named ``<block type>/<name>``, so that a run resumed or rerun on another host finds its stages cached.

A block is made once per team (the README shows an ``s3-bucket`` one; any S3-compatible store such as MinIO works
through its endpoint URL) and holds its credentials on the server: ``video2bt deploy --results-block`` only names
it, and no credential passes through video2bt's arguments, logs or store.
"""

from __future__ import annotations

import re

from flows.pipelines import PipelineError

SLUG = re.compile(r"^[a-z0-9-]+/[A-Za-z0-9_-]+$")
"""``<block type slug>/<block name>``, e.g. ``s3-bucket/team-results``."""

PACKAGES = {"s3-bucket": "prefect-aws (pip install 'video2bt[s3]')", "gcs-bucket": "prefect-gcp"}
"""Which package brings a block type that Prefect itself does not."""


def check_results_block(slug: str) -> str:
    """``slug`` when it names a storage block on the current server that results can be written to; else a
    :class:`~flows.pipelines.PipelineError` saying what is wrong and which blocks there are."""
    from prefect.blocks.core import Block
    from prefect.filesystems import WritableFileSystem

    if not SLUG.match(slug):
        raise PipelineError(
            f"--results-block {slug!r} is no block name; valid: <block type>/<name>, e.g. s3-bucket/team"
        )
    try:
        block = Block.load(slug)
    except ValueError as exc:
        if "Unable to find block document" in str(exc) or "not found" in str(exc).lower():
            raise PipelineError(
                f"--results-block {slug!r}: the server has no such block; it has: {_blocks()}"
            ) from None
        if "No class found for dispatch key" in str(exc) or "block type" in str(exc).lower():
            raise _cannot_load(slug) from None
        raise
    except KeyError:  # Prefect's registry of block classes has no such type here
        raise _cannot_load(slug) from None
    if not isinstance(block, WritableFileSystem):
        raise PipelineError(
            f"--results-block {slug!r} is a {type(block).__name__}, which cannot hold results; "
            f"valid: a storage block (s3-bucket, local-file-system, …); the server has: {_blocks()}"
        )
    return slug


def _cannot_load(slug: str) -> PipelineError:
    """The error for a block type this host has no class for, naming the package that brings it."""
    kind = slug.split("/", 1)[0]
    needs = PACKAGES.get(kind, f"the package that defines block type {kind!r}")
    return PipelineError(f"--results-block {slug!r}: this host cannot load {kind!r} blocks: install {needs}")


def _blocks() -> list[str]:
    """The server's block documents as ``type/name`` (none: an empty list)."""
    from prefect.client.orchestration import get_client

    with get_client(sync_client=True) as client:
        docs = client.read_block_documents()
    return sorted(f"{d.block_type.slug}/{d.name}" for d in docs if d.block_type is not None and d.name)
