"""Batches run without the GIL: another Python thread keeps running during the call."""

import threading
import time

import numpy as np

import urkin
from conftest import seeded_poses


def test_another_thread_runs_python_while_a_batch_is_solved():
    robot = urkin.Robot.preset("ur10e")
    _, T = seeded_poses(robot, 200_000, seed=5)
    calls = []
    done = threading.Event()

    def solve():
        for _ in range(3):
            start = time.perf_counter()
            robot.ik(T)
            calls.append((start, time.perf_counter()))
        done.set()

    ticks = []
    worker = threading.Thread(target=solve)
    worker.start()
    # Held by the call, the GIL would let this loop run only before and after each call.
    while not done.is_set():
        ticks.append(time.perf_counter())
    worker.join()
    # Ticks in each tenth of each call: with the GIL released the other thread runs all along;
    # held, it would run only in the few milliseconds NumPy releases it to allocate the outputs.
    ticks = np.array(ticks)
    busy = 0
    for start, end in calls:
        edges = np.linspace(start, end, 11)
        busy += int((np.histogram(ticks, bins=edges)[0] > 0).sum())
    assert busy >= 20, f"the other thread ran in {busy} of {10 * len(calls)} tenths of the calls"


def test_threads_calling_at_once_get_their_own_answers():
    robot = urkin.Robot.preset("ur5e")
    batches = [seeded_poses(robot, 3000, seed=s)[1] for s in range(4)]
    expected = [robot.ik(T).q for T in batches]
    results = [None] * 4

    def run(i):
        results[i] = robot.ik(batches[i]).q

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected):
        np.testing.assert_array_equal(got, want)
