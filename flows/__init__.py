"""Prefect flows, the ``video2bt`` command line, deployments."""
