"""Schema migrations of the artifact store: an ordered list, applied once each, idempotently."""

from __future__ import annotations

MIGRATIONS: tuple[tuple[int, str, str], ...] = (
    (
        1,
        "runs, artifacts, reviews, executions, metrics",
        """
        CREATE TABLE IF NOT EXISTS runs (
            id VARCHAR PRIMARY KEY,
            flow VARCHAR NOT NULL,
            inputs_sha256 VARCHAR NOT NULL,
            inputs JSON,
            status VARCHAR NOT NULL,
            started TIMESTAMPTZ NOT NULL,
            finished TIMESTAMPTZ,
            error VARCHAR
        );
        CREATE SEQUENCE IF NOT EXISTS artifact_ids;
        CREATE TABLE IF NOT EXISTS artifacts (
            id BIGINT PRIMARY KEY DEFAULT nextval('artifact_ids'),
            run_id VARCHAR NOT NULL,
            stage VARCHAR NOT NULL,
            name VARCHAR NOT NULL,
            kind VARCHAR NOT NULL,
            payload JSON,
            blob BLOB,
            sha256 VARCHAR NOT NULL,
            created TIMESTAMPTZ NOT NULL,
            UNIQUE (run_id, stage, name)
        );
        CREATE SEQUENCE IF NOT EXISTS review_ids;
        CREATE TABLE IF NOT EXISTS reviews (
            id BIGINT PRIMARY KEY DEFAULT nextval('review_ids'),
            run_id VARCHAR NOT NULL,
            stage VARCHAR NOT NULL,
            round INTEGER NOT NULL,
            approved BOOLEAN NOT NULL,
            feedback VARCHAR NOT NULL,
            reviewer VARCHAR NOT NULL,
            time TIMESTAMPTZ NOT NULL,
            UNIQUE (run_id, stage, round)
        );
        CREATE SEQUENCE IF NOT EXISTS execution_ids;
        CREATE TABLE IF NOT EXISTS executions (
            id BIGINT PRIMARY KEY DEFAULT nextval('execution_ids'),
            run_id VARCHAR NOT NULL,
            name VARCHAR NOT NULL,
            seed INTEGER NOT NULL,
            disturbance VARCHAR NOT NULL,
            recovery BOOLEAN NOT NULL,
            success BOOLEAN NOT NULL,
            subtasks INTEGER NOT NULL,
            completed INTEGER NOT NULL,
            disturbances INTEGER NOT NULL,
            recovered INTEGER NOT NULL,
            report JSON NOT NULL,
            created TIMESTAMPTZ NOT NULL,
            UNIQUE (run_id, name)
        );
        CREATE TABLE IF NOT EXISTS metrics (
            run_id VARCHAR NOT NULL,
            name VARCHAR NOT NULL,
            value DOUBLE NOT NULL,
            unit VARCHAR NOT NULL,
            created TIMESTAMPTZ NOT NULL,
            PRIMARY KEY (run_id, name)
        );
        """,
    ),
    (
        2,
        "provenance of runs: parent run (reruns) and versions",
        """
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS parent VARCHAR;
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS provenance JSON;
        """,
    ),
    (
        3,
        "owner process and heartbeat of runs: a run whose process died is marked crashed",
        """
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS owner_pid INTEGER;
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS owner_host VARCHAR;
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS owner_start VARCHAR;
        ALTER TABLE runs ADD COLUMN IF NOT EXISTS heartbeat TIMESTAMPTZ;
        """,
    ),
)
"""(version, description, SQL). Append new migrations; never edit an applied one."""

LATEST = MIGRATIONS[-1][0]
