"""The GIL is released while C++ computes: Python threads run during a batch, and two threads
evaluate a batch faster than one when the machine gives the process two CPUs."""
import os
import threading
import time

import numpy as np
import pytest


def cpus():
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def batch(problem, k, seed=0):
    lower, upper = problem.bounds
    return lower + np.random.default_rng(seed).random((k, problem.dimension)) * (upper - lower)


def test_python_runs_while_a_batch_computes(problem_a):
    x = batch(problem_a, 3000)
    ticks, done = [0], threading.Event()

    def spin():
        while not done.is_set():
            ticks[0] += 1
    spinner = threading.Thread(target=spin)
    spinner.start()
    time.sleep(0.01)
    before = ticks[0]
    problem_a.fitness_batch(x)  # ~50 ms of CPU: with the GIL held the spinner could not tick
    during = ticks[0] - before
    done.set()
    spinner.join()
    assert during > 1000, f"the Python thread ticked {during} times during the batch: the GIL seems held"


@pytest.mark.skipif(cpus() < 2, reason="only one CPU is available: two threads cannot be faster")
def test_two_threads_evaluate_a_batch_faster_than_one(problem_a):
    x = batch(problem_a, 3000)
    halves = [np.ascontiguousarray(x[:1500]), np.ascontiguousarray(x[1500:])]

    def one():
        t0, c0 = time.perf_counter(), time.process_time()
        problem_a.fitness_batch(x)
        return time.perf_counter() - t0, time.process_time() - c0

    def two():
        threads = [threading.Thread(target=problem_a.fitness_batch, args=(h,)) for h in halves]
        t0, c0 = time.perf_counter(), time.process_time()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return time.perf_counter() - t0, time.process_time() - c0

    # Interleaved, best of five each: the machine is shared, so compare throughput in one test.
    samples = [(one(), two()) for _ in range(5)]
    t1 = min(s[0][0] for s in samples)
    t2, cpu2 = min((s[1] for s in samples), key=lambda s: s[0])
    if cpu2 / t2 < 1.3:  # the scheduler gave this process less than ~1.3 CPUs while two threads ran
        pytest.skip(f"the machine is loaded: two threads got {cpu2 / t2:.2f} CPUs' worth "
                    f"(1 thread {t1:.4f} s, 2 threads {t2:.4f} s); throughput cannot be compared now")
    assert t2 < 0.8 * t1, f"1 thread {t1:.4f} s, 2 threads {t2:.4f} s"
