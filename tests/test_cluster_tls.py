"""``--scheduler tls://``: a sweep on a loopback Dask cluster that speaks only TLS, with
temporary certificates made by ``openssl``; the certificates from the options or from the
Dask configuration, and the refusals (none given, a missing file, a stranger's CA, plain
TCP to a TLS scheduler), each one line."""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from bimanual.cli import main
from bimanual.experiments.cluster import ClusterExecutor, TLSFiles, security_for
from bimanual.experiments.parallel import InProcess, Job, run_jobs
from bimanual.experiments.study import load_study
from bimanual.experiments.sweep import run_study
from spatial_graph.errors import ConfigurationError

pytestmark = pytest.mark.slow  # a Dask cluster with TLS: seconds to start

distributed = pytest.importorskip("distributed")
dask = pytest.importorskip("dask")

_STUDY = "study: tls\ntasks: [uni-r]\nseeds: 2\nmax_time_s: 0.05\n"


def _openssl(*args: str, cwd: Path) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=60)


def _authority(folder: Path, name: str) -> dict[str, str]:
    """A certificate authority and one certificate it signed (for 127.0.0.1), in
    ``folder``: the paths of ``ca``, ``cert`` and ``key``."""
    folder.mkdir()
    _openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key",
             "-out", "ca.pem", "-days", "1", "-subj", f"/CN={name}-ca", cwd=folder)  # fmt: skip
    _openssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "key.pem", "-out", "req.csr",
             "-subj", "/CN=localhost", cwd=folder)  # fmt: skip
    (folder / "ext.cnf").write_text("subjectAltName=IP:127.0.0.1,DNS:localhost\n")
    _openssl("x509", "-req", "-in", "req.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
             "-CAcreateserial", "-out", "cert.pem", "-days", "1", "-extfile", "ext.cnf",
             cwd=folder)  # fmt: skip
    return {k: str(folder / f) for k, f in (("ca", "ca.pem"), ("cert", "cert.pem"),
                                            ("key", "key.pem"))}  # fmt: skip


@pytest.fixture(scope="module")
def certs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, str]]:
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed")
    base = tmp_path_factory.mktemp("tls")
    return {"ours": _authority(base / "ours", "ours"), "other": _authority(base / "other", "x")}


@pytest.fixture(scope="module")
def tls_address(certs: dict[str, dict[str, str]]) -> Iterator[str]:
    ours = certs["ours"]
    security = distributed.Security(
        tls_ca_file=ours["ca"],
        tls_scheduler_cert=ours["cert"],
        tls_scheduler_key=ours["key"],
        tls_worker_cert=ours["cert"],
        tls_worker_key=ours["key"],
        tls_client_cert=ours["cert"],
        tls_client_key=ours["key"],
        require_encryption=True,
    )
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        protocol="tls://",
        security=security,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        assert cluster.scheduler_address.startswith("tls://127.0.0.1:")
        yield cluster.scheduler_address


@pytest.fixture()
def study_file(tmp_path: Path) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(_STUDY)
    return path


def test_a_sweep_over_tls_gives_the_local_table(
    tls_address: str,
    certs: dict[str, dict[str, str]],
    study_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    ours = certs["ours"]
    local = run_study(load_study(study_file), tmp_path / "local", InProcess(), desc=None)
    argv = ["experiment", "sweep", str(study_file), "--scheduler", tls_address,
            "--tls-ca-file", ours["ca"], "--tls-cert", ours["cert"], "--tls-key", ours["key"],
            "--out", str(tmp_path / "tls"), "--json"]  # fmt: skip
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["runs"], data["executed"]) == (2, 2)
    for name in ("results.csv", "results.parquet"):
        assert (tmp_path / "tls" / name).read_bytes() == (tmp_path / "local" / name).read_bytes()
    assert local.executed == 2


def test_the_certificates_may_come_from_the_dask_configuration(
    tls_address: str, certs: dict[str, dict[str, str]]
) -> None:
    ours = certs["ours"]
    config = {
        "distributed.comm.tls.ca-file": ours["ca"],
        "distributed.comm.tls.client.cert": ours["cert"],
        "distributed.comm.tls.client.key": ours["key"],
    }
    with dask.config.set(config):
        result = run_jobs([Job(1, pow, (2, 3))], executor=ClusterExecutor(tls_address), desc=None)
    assert result == [(1, 8)]


def test_tls_without_certificates_is_one_line(
    tls_address: str, study_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = {
        "distributed.comm.tls.ca-file": None,
        "distributed.comm.tls.client.cert": None,
        "distributed.comm.tls.client.key": None,
    }
    with dask.config.set(empty):
        with pytest.raises(ConfigurationError, match="needs certificates"):
            security_for(tls_address)
        argv = ["experiment", "sweep", str(study_file), "--scheduler", tls_address,
                "--out", str(tmp_path / "o")]  # fmt: skip
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--tls-ca-file" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_a_missing_certificate_file_is_named(
    tls_address: str,
    certs: dict[str, dict[str, str]],
    study_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    ours = certs["ours"]
    argv = ["experiment", "sweep", str(study_file), "--scheduler", tls_address,
            "--tls-ca-file", ours["ca"], "--tls-cert", str(tmp_path / "nope.pem"),
            "--tls-key", ours["key"], "--out", str(tmp_path / "o")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--tls-cert" in err and "nope.pem" in err and len(err.strip().splitlines()) == 1


def test_a_certificate_of_another_authority_is_refused(
    tls_address: str, certs: dict[str, dict[str, str]]
) -> None:
    other = certs["other"]
    stranger = TLSFiles(other["ca"], other["cert"], other["key"])
    executor = ClusterExecutor(tls_address, timeout_s=3.0, tls=stranger)
    with pytest.raises(ConfigurationError, match="cannot reach the Dask scheduler at tls://"):
        run_jobs([Job(1, pow, (2, 3))], executor=executor, desc=None)


def test_plain_tcp_to_a_tls_scheduler_is_refused(tls_address: str) -> None:
    executor = ClusterExecutor(tls_address.replace("tls://", "tcp://"), timeout_s=3.0)
    with pytest.raises(ConfigurationError, match="cannot reach the Dask scheduler at tcp://"):
        run_jobs([Job(1, pow, (2, 3))], executor=executor, desc=None)
