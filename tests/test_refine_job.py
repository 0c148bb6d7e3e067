"""The refinement worker (arap_gs.bridge.refine_job.RefineJob) with the real engine, without Blender.

A small stretched cylinder on a ground (tests/refine_scenes.py), two 32 x 32 orbit views, prior "none" and a few
iterations keep each run well under a second. The job is polled from this (the main) thread as the
modal operator does.
"""

import re
import threading
import time

import pytest

import arap_gs
from arap_gs.bridge.refine_job import RefineJob
from refine_scenes import object_on_ground, orbit

ATTRIBUTES = ("means", "log_scales", "rotations", "opacity", "f_dc", "f_rest")
OPTIONS = dict(prior="none", threads=1)
TIMEOUT = 60.0  # seconds; a guard against a job that never ends, far above the expected run time


N_OBJECT = 400


@pytest.fixture(scope="module")
def edit():
    # The edit is made directly (the cylinder stretched 1.5x upwards), so that these tests need only
    # the refinement, not the deformer.
    original = object_on_ground(n_object=N_OBJECT, n_ground=300)
    deformed = original.copy()
    deformed.means[:N_OBJECT, 2] *= 1.5
    return deformed, original, orbit(deformed, original, count=2, size=32)


def snapshot(scene):
    return {name: getattr(scene, name).tobytes() for name in ATTRIBUTES}


def poll_until_done(job):
    """Every state poll() returned, polling as a modal operator's timer does."""
    states = [job.poll()]
    deadline = time.monotonic() + TIMEOUT
    while states[-1] == "running":
        assert time.monotonic() < deadline, "the job did not end"
        time.sleep(0.005)
        states.append(job.poll())
    return states


def test_a_job_runs_to_the_end(edit):
    deformed, original, cams = edit
    before = snapshot(deformed)
    job = RefineJob(deformed, original, cams, iterations=5, **OPTIONS)
    assert job.fraction() == 0.0 and job.started is None and not job.done
    assert job.status() == "ARAP-GS refine: preparing supervision (renders, prior)..."
    assert job.start() is job
    states = poll_until_done(job)
    assert states[0] == "running" and states[-1] == "finished"
    assert set(states[:-1]) == {"running"}
    assert job.done and job.wait(0) and job.error is None and not job.cancelled
    assert isinstance(job.result, arap_gs.Scene) and job.result is not deformed
    report = job.report
    assert report["iterations_run"] == 5 and not report["cancelled"] and len(report["loss"]) == 5
    assert (job.iteration, job.iterations) == (5, 5) and job.fraction() == 1.0
    assert job.loss == pytest.approx(report["loss"][-1]) and job.seconds_left >= 0
    assert job.status() == (f"ARAP-GS refine: iteration 5/5, loss {job.loss:.4f}, "
                            f"about {job.seconds_left:.0f} s left (Esc cancels)")
    assert re.fullmatch(r"ARAP-GS refine: iteration 5/5, loss \d+\.\d{4}, about \d+ s left \(Esc cancels\)",
                        job.status())
    assert snapshot(deformed) == before  # the input is not modified
    # The same result as the engine called directly (deterministic for a seed and one thread).
    direct, _ = arap_gs.refine(deformed, original, cams, iterations=5, **OPTIONS)
    assert snapshot(job.result) == snapshot(direct)


def test_status_text_while_running():
    job = RefineJob(None, None, None)
    job.iteration, job.iterations, job.loss, job.seconds_left = 3, 40, 0.123456, 12.4
    assert job.status() == "ARAP-GS refine: iteration 3/40, loss 0.1235, about 12 s left (Esc cancels)"
    assert job.fraction() == pytest.approx(3 / 40)
    job.loss = job.seconds_left = None
    assert job.status() == "ARAP-GS refine: iteration 3/40 (Esc cancels)"


def test_cancel_from_another_thread(edit):
    deformed, original, cams = edit
    before = snapshot(deformed)
    job = RefineJob(deformed, original, cams, iterations=100000, **OPTIONS)
    cancelled_at = []

    def cancel_after_two_iterations():
        deadline = time.monotonic() + TIMEOUT
        while job.iteration < 2 and time.monotonic() < deadline:
            time.sleep(0.002)
        cancelled_at.append(job.iteration)
        job.cancel()

    canceller = threading.Thread(target=cancel_after_two_iterations)
    job.start()
    canceller.start()
    states = poll_until_done(job)
    canceller.join()
    assert states[-1] == "cancelled" and set(states[:-1]) == {"running"}
    assert job.cancelled and job.error is None
    report = job.report
    assert report["cancelled"] and cancelled_at[0] <= report["iterations_run"] < 100000
    assert job.iteration == report["iterations_run"] == len(report["loss"])
    assert 0 < job.fraction() < 1
    # Cancelled: the state tells the caller not to write the partial result; the input is untouched.
    assert snapshot(deformed) == before


def test_a_listener_returning_true_cancels(edit):
    deformed, original, cams = edit
    calls, threads = [], set()

    def listener(iteration, iterations, loss, seconds_left):
        calls.append((iteration, iterations, loss, seconds_left))
        threads.add(threading.current_thread())
        return iteration == 3

    job = RefineJob(deformed, original, cams, listener=listener, iterations=50, **OPTIONS).start()
    assert poll_until_done(job)[-1] == "cancelled"
    assert job.cancelled and job.error is None
    assert job.report["cancelled"] and job.report["iterations_run"] == 3
    assert [c[0] for c in calls] == [1, 2, 3] and all(c[1] == 50 for c in calls)
    assert (job.iteration, job.iterations, job.loss) == calls[-1][:3] and job.fraction() == pytest.approx(3 / 50)
    assert threads and threading.main_thread() not in threads  # told from the worker thread


def test_a_listener_returning_false_lets_the_job_finish(edit):
    deformed, original, cams = edit
    seen = []
    job = RefineJob(deformed, original, cams, listener=lambda i, *_: seen.append(i) or False, iterations=4,
                    **OPTIONS).start()
    assert poll_until_done(job)[-1] == "finished"
    assert seen == [1, 2, 3, 4] and not job.cancelled


@pytest.mark.parametrize("options, message", [
    (dict(iterations=0), r"^iterations: expected a positive integer, got 0$"),        # checked in Python
    (dict(iterations=3, no_such_setting=1), r"^settings: unknown setting 'no_such_setting'$"),  # by the engine
    (dict(iterations=3, prior_resolution="quarter"), r"prior_resolution: must be 'full', 'half' or 'reduced', got 'quarter'"),
])
def test_invalid_arguments_fail_with_the_engines_error(edit, options, message):
    deformed, original, cams = edit
    job = RefineJob(deformed, original, cams, **{**OPTIONS, **options}).start()
    assert poll_until_done(job)[-1] == "failed"
    assert type(job.error) is ValueError and re.search(message, str(job.error))
    assert job.result is None and job.report is None


def test_bad_inputs_fail(edit):
    deformed, original, cams = edit
    job = RefineJob(deformed, object_on_ground(100, 100), cams, iterations=3, **OPTIONS).start()
    assert poll_until_done(job)[-1] == "failed"
    assert isinstance(job.error, ValueError)
    assert "refinement needs the scene the deformation started from" in str(job.error)


def test_an_error_in_the_listener_fails_the_job(edit):
    deformed, original, cams = edit
    failure = RuntimeError("listener broke")

    def listener(iteration, *_):
        if iteration == 2:
            raise failure
        return False

    job = RefineJob(deformed, original, cams, listener=listener, iterations=10, **OPTIONS).start()
    assert poll_until_done(job)[-1] == "failed"
    assert job.error is failure and job.result is None


def test_the_summary_reports_the_wall_time_the_artist_waited(edit):
    """Refine's report is the wall time from start to end (it once summed the engine's per-stage
    seconds, which hold the stages and their total side by side: about twice the wait)."""
    deformed, original, cams = edit
    t0 = time.monotonic()
    job = RefineJob(deformed, original, cams, iterations=5, **OPTIONS).start()
    poll_until_done(job)
    waited = time.monotonic() - t0
    assert 0 < job.wall_seconds() <= waited
    assert job.wall_seconds() == job.wall_seconds()  # fixed once the worker ended
    reported = float(re.match(r"Refined cyl in (\d+\.\d) s \(", job.summary("cyl")).group(1))
    assert abs(reported - job.wall_seconds()) <= 0.05
    assert "5 iterations" in job.summary("cyl")
