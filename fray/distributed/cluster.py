"""Reaching a Dask cluster: an existing scheduler over TLS (`--dask ADDRESS` with the
CA, certificate and key PEM files), or a `LocalCluster` of N worker processes
(`--workers N`) that listens only on TLS with throw-away certificates.

Local workers run one task at a time on one thread, with numba and the BLAS-like
libraries capped at one thread, so N workers use N cores and do not oversubscribe.
Their dashboard is off: nothing listens that is not encrypted and authenticated.
"""

from __future__ import annotations

import gc
import logging
import os
from contextlib import contextmanager
from pathlib import Path

__all__ = ["CONNECT_TIMEOUT", "add_cluster_arguments", "security", "open_client", "shut",
           "connect", "check_arguments", "connect_from_args"]

CONNECT_TIMEOUT = 30.0  # seconds to reach a scheduler or to see a first worker

# Thread caps for worker processes, given as the workers' own environment. Not as Dask's
# pre-spawn environment: the nanny writes that into os.environ of the process that starts
# the cluster (here the client), and numba there then refuses its next compile
# ("Cannot set NUMBA_NUM_THREADS to a different value once the threads have been
# launched"). Tasks also render with threads=1, so the cap holds either way.
_ONE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               "OPENBLAS_NUM_THREADS": "1"}


def add_cluster_arguments(p):
    """The options of the commands that can run on Dask (`fray render`, `fray animate`)."""
    from ..cli.common import positive
    from .assembly import DEFAULT_TILE

    g = p.add_argument_group("Dask (rendering across processes or machines)")
    # --dask or --workers: checked by connect_from_args, since argparse's parents (fray
    # animate takes render's options) move a mutually exclusive group out of its group
    g.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="send the work to this Dask scheduler (e.g. tls://host:8786)")
    g.add_argument("--workers", type=positive(int), default=None, metavar="N",
                   help="start a local Dask cluster of N worker processes (TLS)")
    g.add_argument("--tls-ca", metavar="PEM", help="CA certificate of the cluster (--dask)")
    g.add_argument("--tls-cert", metavar="PEM", help="this client's certificate (--dask)")
    g.add_argument("--tls-key", metavar="PEM",
                   help="this client's private key, if not in --tls-cert (--dask)")
    g.add_argument("--require-encryption", action="store_true",
                   help="refuse any unencrypted connection (--dask)")
    g.add_argument("--timeout", type=positive(float), default=24 * 3600.0, metavar="S",
                   help="give up if the work is not done after S seconds (default: 1 day)")
    g.add_argument("--tile", type=positive(int), default=DEFAULT_TILE, metavar="PIXELS",
                   help=f"a still's tiles are PIXELS a side (default {DEFAULT_TILE})")


def security(ca=None, cert=None, key=None, require_encryption=False):
    """A `distributed.security.Security` from PEM files (each checked readable), or None
    when no TLS option is given."""
    from distributed.security import Security

    if not (ca or cert or key or require_encryption):
        return None
    for what, f in (("CA certificate", ca), ("certificate", cert), ("key", key)):
        if f is not None and not (Path(f).is_file() and os.access(f, os.R_OK)):
            raise ValueError(f"TLS {what} {f}: no such readable file")
    if (ca is None) != (cert is None):
        raise ValueError("TLS needs both the CA certificate (--tls-ca) and this client's "
                         "certificate (--tls-cert)")
    return Security(tls_ca_file=ca, tls_client_cert=cert, tls_client_key=key,
                    require_encryption=require_encryption)


def _local_cluster(n):
    """N worker processes on 127.0.0.1, TLS only. Dask starts an HTTP server in the
    scheduler and each worker even without a dashboard: they are given no routes."""
    import dask
    from distributed import LocalCluster
    from distributed.security import Security

    with dask.config.set({"distributed.scheduler.http.routes": [],
                          "distributed.worker.http.routes": []}):
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                            security=Security.temporary(), dashboard_address=None,
                            host="127.0.0.1", env=dict(_ONE_THREAD),
                            silence_logs=logging.ERROR)


def open_client(address=None, workers=None, sec=None, timeout=CONNECT_TIMEOUT):
    """(client, local cluster or None): a `distributed.Client` on the scheduler at
    `address` (with Security `sec`), or on a new local cluster of `workers` processes,
    once it has a worker (waiting at most `timeout` s for each step)."""
    from distributed import Client

    cluster = _local_cluster(workers) if workers else None
    try:
        if cluster is not None:
            client = Client(cluster, security=cluster.security, timeout=timeout)
        else:
            client = Client(address, security=sec, timeout=timeout)
    except BaseException:
        if cluster is not None:
            cluster.close(timeout=timeout)
        raise
    try:
        client.wait_for_workers(1, timeout=timeout)
    except BaseException:
        shut(client, cluster)
        raise
    return client, cluster


def shut(client, cluster, timeout=CONNECT_TIMEOUT):
    """Close the client, then the local cluster if there is one."""
    try:
        client.close(timeout=timeout)
    finally:
        if cluster is not None:
            cluster.close(timeout=timeout)


@contextmanager
def connect(address=None, workers=None, sec=None, timeout=CONNECT_TIMEOUT):
    """`open_client` as a context: the client is closed (and the local cluster) after."""
    client, cluster = open_client(address, workers, sec, timeout)
    try:
        yield client
    finally:
        shut(client, cluster, timeout)


def check_arguments(args):
    """The Security of the parsed cluster options (None without TLS options), checked
    before any work: one CliError line for a contradiction or a missing PEM file."""
    from ..cli.common import CliError

    if args.dask and args.workers:
        raise CliError("--dask and --workers: give one (a scheduler, or a local cluster)")
    try:
        sec = security(args.tls_ca, args.tls_cert, args.tls_key, args.require_encryption)
    except ValueError as e:
        raise CliError(str(e)) from e
    if args.dask is None and sec is not None:
        raise CliError("the TLS options are for --dask; --workers makes its own certificates")
    return sec


@contextmanager
def connect_from_args(args):
    """`connect` for the parsed cluster options; failing to connect is one CliError line."""
    from ..cli.common import CliError

    sec = check_arguments(args)
    where = args.dask or f"a local cluster of {args.workers} workers"
    failure = None
    try:
        client, cluster = open_client(args.dask, args.workers, sec)
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        failure = f"cannot reach {where}: {type(e).__name__}: {e}"
    if failure is not None:
        # The failed Client is cyclic garbage whose __del__ stops its loop runner; left to
        # a later collection, inside another Client's start, it deadlocks that start
        # (seen in the tests): collect it now, and keep no traceback that holds it.
        gc.collect()
        raise CliError(failure)
    try:
        yield client
    finally:
        shut(client, cluster)
