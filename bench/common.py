"""Shared benchmark helpers: timing with medians, JSON output, machine description."""

import json
import os
import platform
import statistics
import subprocess
import sys
import time

from json_out import write_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))


def median_seconds(fn, repeats, setup=None):
    """Median wall time of fn() over `repeats` runs (setup() runs untimed before each)."""
    times = []
    result = None
    for _ in range(repeats):
        if setup is not None:
            setup()
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, result


def machine():
    info = {"python": platform.python_version(), "cpus": os.cpu_count(), "platform": platform.platform(),
            "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
            "load_average_at_start": os.getloadavg()}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return info


def write_results(path, name, cases, extra=None):
    data = {"benchmark": name, "date": time.strftime("%Y-%m-%d %H:%M:%S"), "machine": machine(), "cases": cases}
    if extra:
        data.update(extra)
    write_json(path, data)
    return data


def run_json_subprocess(code, env=None):
    """Runs Python code in a fresh interpreter (for clean peak-memory figures); returns its JSON stdout."""
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env=dict(os.environ, **(env or {})), cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])
