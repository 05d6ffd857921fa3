"""fray on a real LocalCluster (worker processes, TLS): the same pixels as one process,
through lost workers; no entry without the certificate; a scene's error in one line."""

import gc
import re
import time

import pytest
from dask_helpers import FPS, MOVING, H, W, reference, roundtrip, same_pixels

import fray
from fray.cli import main

distributed = pytest.importorskip("distributed")

TIMEOUT = 60  # seconds any wait of these tests may take


@pytest.fixture(scope="module")
def cluster(warm):
    from fray.distributed.cluster import _local_cluster

    c = _local_cluster(2)
    yield c
    c.close(timeout=TIMEOUT)


@pytest.fixture(scope="module")
def client(cluster):
    c = distributed.Client(cluster, security=cluster.security, timeout=TIMEOUT)
    yield c
    c.close(timeout=TIMEOUT)


@pytest.fixture(scope="module")
def tls_args(cluster, tmp_path_factory):
    """The --dask options of the CLI for the cluster, its certificates in PEM files."""
    d = tmp_path_factory.mktemp("tls")
    sec = cluster.security
    (d / "ca.pem").write_text(sec.tls_ca_file)
    (d / "cert.pem").write_text(sec.tls_client_cert)
    (d / "key.pem").write_text(sec.tls_client_key)
    return ["--dask", cluster.scheduler_address, "--tls-ca", str(d / "ca.pem"),
            "--tls-cert", str(d / "cert.pem"), "--tls-key", str(d / "key.pem"),
            "--require-encryption", "--timeout", str(TIMEOUT), "--quiet"]


def _ready(client):
    client.wait_for_workers(2, timeout=TIMEOUT)  # after a kill, the nanny's restart


def test_cluster_listens_only_on_tls_and_caps_threads(cluster, client):
    from urllib.error import HTTPError
    from urllib.request import urlopen

    assert cluster.scheduler_address.startswith("tls://")
    assert all(w.worker_address.startswith("tls://") for w in cluster.workers.values())
    port = client.scheduler_info()["services"]["dashboard"]  # Dask's HTTP server ...
    with pytest.raises(HTTPError, match="404"):  # ... serves nothing: no dashboard
        urlopen(f"http://127.0.0.1:{port}/health", timeout=5)
    threads = client.run(lambda: __import__("numba").config.NUMBA_NUM_THREADS)
    assert set(threads.values()) == {1}


@pytest.mark.parametrize("aa", [None, 0.1])
def test_tiled_still_is_the_single_process_render(client, tls_args, tmp_path, aa):
    _ready(client)
    out = tmp_path / "still.exr"
    extra = [] if aa is None else ["--aa", str(aa)]
    assert main(["render", str(MOVING), "-W", str(W), "-H", str(H), "--tile", "10",
                 "-o", str(out), *extra, *tls_args]) == 0
    got = fray.Image.load(out)
    assert got.metadata["tiles_done"] == "12/12"
    assert same_pixels(got, roundtrip(reference(aa=aa), tmp_path / "ref.exr"))


def test_animation_is_the_single_process_render_frame_by_frame(client, tls_args, tmp_path,
                                                               capsys):
    _ready(client)
    pattern = str(tmp_path / "f_###.exr")
    args = ["animate", str(MOVING), "--frames", "0:6", "-W", str(W), "-H", str(H),
            "-o", pattern, *tls_args]
    assert main(args) == 0
    for n in range(6):
        got = fray.Image.load(tmp_path / f"f_{n:03d}.exr")
        assert int(got.metadata["frame"]) == n  # EXR metadata is text
        assert float(got.metadata["t"]) == pytest.approx(n / FPS)
        assert same_pixels(got, roundtrip(reference(n), tmp_path / "ref.exr"))
    capsys.readouterr()
    assert main(args) == 0  # all on disk: nothing to do
    assert "6 of 6 frames already on disk" in capsys.readouterr().err


def test_killed_worker_does_not_change_the_frames(client, tmp_path):
    from fray.distributed.progress import run_all
    from fray.distributed.tasks import frame_key, make_job, render_frame

    _ready(client)
    marker = tmp_path / "die"
    marker.touch()
    job = make_job(MOVING, {"die_marker": str(marker)}, width=W, height=H, fps=FPS)
    futures = [client.submit(render_frame, job, n, str(tmp_path / f"f{n}.exr"),
                             key=frame_key(job, n), pure=True) for n in range(4)]
    done = []
    run_all(client, futures, done.append, timeout=TIMEOUT, quiet=True)
    assert not marker.exists()  # claimed: the worker that took frame 2 died in it
    assert sorted(d["frame"] for d in done) == [0, 1, 2, 3]
    for n in range(4):
        assert same_pixels(fray.Image.load(tmp_path / f"f{n}.exr"),
                           roundtrip(reference(n), tmp_path / "ref.exr"))


def test_client_without_the_certificate_cannot_connect(cluster, capsys):
    from distributed.security import Security

    addr = cluster.scheduler_address
    attempts = [
        ((OSError, TimeoutError, TypeError, ValueError), addr, {}),  # no TLS at all
        ((OSError, TimeoutError), addr, {"security": Security.temporary()}),  # another CA
        # plain text: refused; under load distributed's loop runner may give up on its
        # own start first and say so by an AssertionError (distributed/utils.py)
        ((OSError, TimeoutError, AssertionError), addr.replace("tls://", "tcp://"), {}),
    ]
    for errors, address, kw in attempts:
        with pytest.raises(errors):
            distributed.Client(address, timeout=5, **kw)
        # A failed Client is cyclic garbage whose __del__ stops its loop runner; collected
        # inside the next Client's start, that deadlocks (seen here): collect it now.
        gc.collect()
    assert main(["render", str(MOVING), "-W", "8", "-H", "8", "--dask", addr]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fray: error: cannot reach {addr}") and err.count("\n") == 1


def test_scene_raising_on_a_worker_is_one_line_naming_its_line(client, tls_args, tmp_path,
                                                              capsys):
    _ready(client)
    line = next(i for i, text in enumerate(MOVING.read_text().splitlines(), 1)
                if "raise ZeroDivisionError" in text)
    start = time.perf_counter()
    status = main(["animate", str(MOVING), "--frames", "0:6", "--set", "fail_at=3",
                   "-W", str(W), "-H", str(H), "-o", str(tmp_path / "f_##.exr"), *tls_args])
    assert status == 2 and time.perf_counter() - start < TIMEOUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert re.match(rf"fray: error: {re.escape(str(MOVING.resolve()))}:{line}: error in "
                    r"scene\(\): ZeroDivisionError: frame 3 cannot be made", err), err


def test_ctrl_c_cancels_what_is_pending_and_keeps_what_is_done(client, tmp_path):
    from fray.distributed.progress import run_all
    from fray.distributed.tasks import frame_key, make_job, render_frame

    _ready(client)
    job = make_job(MOVING, width=W, height=H, fps=FPS, seed=5)
    futures = [client.submit(render_frame, job, n, str(tmp_path / f"f{n}.exr"),
                             key=frame_key(job, n), pure=True) for n in range(24)]

    def interrupt(done):  # Ctrl-C as the first frame comes in
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_all(client, futures, interrupt, timeout=TIMEOUT, quiet=True)
    # every frame is finished or cancelled, none left running; with 2 workers and 24
    # frames some were still pending (how many depends on the machine's load)
    status = [f.status for f in futures]
    assert set(status) <= {"finished", "cancelled"} and "cancelled" in status, status
    kept = [f.result(TIMEOUT)["frame"] for f in futures if f.status == "finished"]
    assert kept  # the frame that came in before the Ctrl-C, at least
    for n in kept:  # written whole, with the single-process pixels
        assert same_pixels(fray.Image.load(tmp_path / f"f{n}.exr"),
                           roundtrip(reference(n, seed=5), tmp_path / "ref.exr"))
