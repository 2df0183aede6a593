"""A Dask worker plugin (imported only where dask.distributed is): workers of our own
LocalCluster ignore SIGINT, so a terminal's Ctrl-C, which reaches the whole process group,
is handled by the client alone (it cancels the tasks and closes the cluster) instead of
killing every worker with a traceback."""

from __future__ import annotations

import signal
import threading

from distributed import WorkerPlugin


class IgnoreSigint(WorkerPlugin):
    """Also covers workers a nanny restarts after a crash (plugins are set up on each)."""

    name = "scanray-ignore-sigint"

    def setup(self, worker) -> None:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
