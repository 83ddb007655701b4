"""The Dask LocalCluster that python/sweep.py and python/calibrate.py run their cases on."""

import signal


def local_client(workers, preload):
    """A client of a LocalCluster of `workers` single-threaded worker processes that import the
    module `preload` as they start (the FMU's instance is per process, and one thread per core
    keeps the cores busy). A Ctrl-C reaches the terminal's whole process group, and only this
    process is to act on it (each worker would print a traceback): the workers inherit SIGINT
    ignored from their start here (so a Ctrl-C while the cluster starts goes unheard: press it
    again), and the preload module's `dask_setup` ignores it again in a worker the nanny
    restarts. No dashboard: it needs bokeh, and several clusters (the tests) must not contend for
    its port."""
    from dask.distributed import Client, LocalCluster

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            preload=[preload],
        )
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster)
