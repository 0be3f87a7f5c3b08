"""Stage results in an S3 bucket (moto's S3 server on 127.0.0.1 standing in for S3 or MinIO): ``video2bt deploy
--results-block s3-bucket/NAME`` makes every run of the pool keep its results there, so a video planned on one host
comes back cached on another host that never saw it, neither keeping results of its own."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from prefect.blocks.system import Secret
from prefect.settings import PREFECT_API_URL, temporary_settings

from storage import Store
from tests.flows.plan_processes import cli
from tests.flows.team_processes import create_run, host_env, start_worker, state_of, wait_until

pytestmark = pytest.mark.slow

FINAL = ("COMPLETED", "FAILED", "CRASHED", "CANCELLED")


@pytest.fixture
def s3(tmp_path: Path) -> Iterator[str]:
    """moto's S3 server on a free 127.0.0.1 port: its endpoint URL."""
    moto = shutil.which("moto_server", path=str(Path(sys.executable).parent))  # the venv's, whatever PATH says
    assert moto, "moto_server is missing: pip install 'moto[server]' (a dev dependency)"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = (tmp_path / "moto.log").open("wb")
    proc = subprocess.Popen([moto, "-H", "127.0.0.1", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while True:
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            assert time.monotonic() < deadline and proc.poll() is None, (tmp_path / "moto.log").read_text()
            time.sleep(0.2)
        yield f"http://127.0.0.1:{port}"
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        log.close()


def _bucket_block(api: str, endpoint: str, bucket: str, name: str) -> None:
    """What a team does once (the README's snippet): a bucket, and an ``s3-bucket`` block naming it."""
    import boto3
    from prefect_aws import AwsCredentials, S3Bucket
    from prefect_aws.client_parameters import AwsClientParameters

    keys = {"aws_access_key_id": "team-key", "aws_secret_access_key": "team-secret"}
    boto3.client("s3", endpoint_url=endpoint, region_name="us-east-1", **keys).create_bucket(Bucket=bucket)
    with temporary_settings(updates={PREFECT_API_URL: api}):
        creds = AwsCredentials(
            **keys, region_name="us-east-1", aws_client_parameters=AwsClientParameters(endpoint_url=endpoint)
        )
        S3Bucket(bucket_name=bucket, credentials=creds, bucket_folder="results").save(name, overwrite=True)


def _objects(endpoint: str, bucket: str) -> list[str]:
    import boto3

    s3 = boto3.client(
        "s3", endpoint_url=endpoint, region_name="us-east-1",
        aws_access_key_id="team-key", aws_secret_access_key="team-secret",
    )  # fmt: skip
    return [o["Key"] for o in s3.list_objects_v2(Bucket=bucket).get("Contents", [])]


def test_results_in_a_bucket_are_found_cached_by_another_host(
    real_server: str, s3: str, demo_video: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    store = str(tmp_path / "team.duckdb")
    monkeypatch.setenv("VIDEO2BT_DB", store)
    hosts = [host_env(tmp_path / f"host{i}", store) for i in range(2)]
    _bucket_block(real_server, s3, "video2bt-results", "team-results")

    with temporary_settings(updates={PREFECT_API_URL: real_server}):
        Secret(value="not a place for results").save("team-token", overwrite=True)
    refused = {
        "s3-bucket/nope": "the server has no such block",  # and which there are:
        "secret/team-token": "is a Secret, which cannot hold results",
        "team-results": "is no block name; valid: <block type>/<name>",
    }
    for slug, said in refused.items():
        wrong = cli(hosts[0], "deploy", "--server", real_server, "--pool", "s3", "--results-block", slug)
        assert wrong.returncode != 0 and wrong.stderr.count("\n") == 1, wrong.stderr
        assert said in wrong.stderr, wrong.stderr
        if "/" in slug:  # a block that is missing or of the wrong kind: the message lists the ones there are
            assert "s3-bucket/team-results" in wrong.stderr, wrong.stderr
        assert "not a place for results" not in wrong.stderr
    deployed = cli(
        hosts[0], "deploy", "--server", real_server, "--pool", "s3", "--results-block", "s3-bucket/team-results"
    )
    assert deployed.returncode == 0, deployed.stderr[-3000:]
    assert "stage results of their runs: block s3-bucket/team-results" in deployed.stdout
    assert "team-secret" not in deployed.stdout + deployed.stderr

    here, there = tmp_path / "a" / "demo.mp4", tmp_path / "b" / "same-demo.mp4"
    for path in (here, there):  # the same video at two paths: the cache keys by content
        path.parent.mkdir()
        shutil.copy(demo_video, path)
    ran = []
    for i, video in enumerate((here, there)):  # one host after the other: the second never saw the first's files
        worker = start_worker(hosts[i], real_server, "s3", tmp_path / f"worker{i}.log")
        try:
            run = create_run(real_server, "plan/plan", {"video": str(video)})
            wait_until(f"plan on host {i}", lambda r=run: state_of(real_server, r)[0] in FINAL, 600, worker.output)
            assert state_of(real_server, run)[0] == "COMPLETED", worker.output()[-4000:]
        finally:
            worker.stop()
        ran.append(worker.output())
    assert _objects(s3, "video2bt-results"), "no result went to the bucket"
    with Store() as st:
        second = st.runs("plan")[0]
        states = {a.stage: a.json()["state"] for a in st.artifacts(second.id) if a.name == "stage_state"}
    assert second.inputs["video"] == str(there)
    assert states and set(states.values()) == {"Cached"}, states  # every stage from the first host's results
    assert "team-secret" not in "".join(ran)
    for i in range(2):  # neither host kept results of its own
        kept = [p for p in (tmp_path / f"host{i}").rglob("*") if p.is_file() and "storage" in p.parts]
        assert not kept, kept
