"""A real Dask cluster on this machine for tests and benchmarks: one ``dask scheduler`` process and N
``dask worker`` processes (``python3 -m distributed.cli.dask_scheduler`` / ``dask_worker``, as the
``dask`` command runs them), on 127.0.0.1 with ports the system picks, started and stopped here.

Nothing waits a fixed time: the scheduler is ready when its scheduler file names its address, the
workers when the scheduler reports them (``Client.wait_for_workers``); every wait is bounded.
Workers run without a nanny, so that killing a worker's process kills the worker.
"""

import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


class LocalDaskCluster:
    def __init__(self, workers=2, threads_per_worker=1, omp_threads=1, timeout=60):
        self.worker_count = workers
        self.threads = threads_per_worker
        self.timeout = timeout
        self.env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"), OMP_NUM_THREADS=str(omp_threads))
        self.folder = tempfile.TemporaryDirectory(prefix="arapgs-dask-")
        self.scheduler = None
        self.workers = []
        self.address = None

    def __enter__(self):
        try:
            self._start_scheduler()
            for _ in range(self.worker_count):
                self.start_worker()
            self.wait_for_workers(self.worker_count)
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc):
        self.stop()

    def _log(self, name):
        return open(os.path.join(self.folder.name, name + ".log"), "wb")

    def _start_scheduler(self):
        address_file = os.path.join(self.folder.name, "scheduler.json")
        self.scheduler = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", address_file],
            env=self.env, stdout=subprocess.DEVNULL, stderr=self._log("scheduler"), start_new_session=True)
        deadline = time.monotonic() + self.timeout
        while self.address is None:
            if self.scheduler.poll() is not None:
                raise RuntimeError(f"the Dask scheduler exited ({self.scheduler.returncode}): {self.log('scheduler')}")
            if time.monotonic() > deadline:
                raise TimeoutError(f"the Dask scheduler wrote no address in {self.timeout} s")
            try:
                with open(address_file) as f:
                    self.address = json.load(f)["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)  # the file appears (complete) when the scheduler listens

    def start_worker(self):
        name = f"worker-{len(self.workers)}"
        proc = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", self.address, "--name", name, "--host", "127.0.0.1",
             "--nthreads", str(self.threads), "--no-nanny", "--no-dashboard", "--death-timeout", str(self.timeout),
             "--local-directory", self.folder.name],
            env=self.env, stdout=subprocess.DEVNULL, stderr=self._log(name), start_new_session=True)
        proc.dask_name = name
        self.workers.append(proc)
        return proc

    def client(self):
        from distributed import Client

        return Client(self.address, timeout=self.timeout, set_as_default=False)

    def wait_for_workers(self, count):
        with self.client() as client:
            client.wait_for_workers(count, timeout=self.timeout)

    def kill_worker(self, index):
        """SIGKILL: the worker dies in the middle of whatever it does."""
        proc = self.workers[index]
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=self.timeout)

    def log(self, name):
        try:
            with open(os.path.join(self.folder.name, name + ".log"), errors="replace") as f:
                return f.read()[-3000:]
        except OSError:
            return ""

    def stop(self):
        for proc in self.workers + ([self.scheduler] if self.scheduler else []):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in self.workers + ([self.scheduler] if self.scheduler else []):
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
        self.workers = []
        self.scheduler = None
        self.folder.cleanup()
