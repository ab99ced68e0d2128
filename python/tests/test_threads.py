"""The GIL is released during a run: another Python thread runs meanwhile, and runs in
several threads at once give the numbers they give one at a time."""

import sys
import threading
import time

import numpy as np

import quadmr

LONG = dict(model="quadrotor", integrator={"name": "rk4", "h": 0.0005}, t_final=20.0,
            output_dt=0.1)


def test_another_thread_runs_while_a_simulation_runs():
    # With a huge switch interval CPython never takes the GIL from a thread: the
    # counting thread, which gives the GIL up at each iteration (sleep(0)), can count
    # only while this thread has released it.  Only simulate's run releases it here.
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1
            time.sleep(0)

    old = sys.getswitchinterval()
    worker = threading.Thread(target=count)
    worker.start()
    try:
        while counter[0] == 0:  # the counter is running
            time.sleep(0.001)
        sys.setswitchinterval(1000.0)
        before = counter[0]
        run = quadmr.simulate(**LONG)
        during = counter[0] - before
    finally:
        sys.setswitchinterval(old)
        stop.set()
        worker.join()
    assert run.status == "ok" and run.stats["steps_slow"] == 40000
    assert during > 0, "no other thread ran during the run: the GIL was held"


def test_runs_in_threads_give_their_serial_numbers():
    settings = [
        dict(model="quadrotor", integrator={"name": "rk4", "h": 0.001}, t_final=3.0),
        dict(model="quadrotor", integrator={"name": "mr-euler-forward", "H": 0.01, "m": 4}, t_final=3.0),
        dict(model="kpr", integrator={"name": "cvode", "rtol": 1e-8}),
        dict(model="quadrotor-rotors", integrator={"name": "arkode-mri", "H": 0.005}, t_final=1.0),
    ]
    serial = [quadmr.simulate(**s) for s in settings]
    results = [None] * len(settings)

    def run(i):
        results[i] = quadmr.simulate(**settings[i])

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(settings))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        assert b.status == "ok" and np.array_equal(a.y, b.y) and np.array_equal(a.t, b.t)


def test_a_python_model_runs_in_two_threads_at_once():
    def decay(t, y, out):
        out[0] = -y[0]
        out[1] = -2.0 * y[1]

    quadmr.register_model("decay-threads", ["a", "b"], decay, partitions={"b": ["b"]},
                          scenarios={"s": {"t_final": 1.0, "initial": [1.0, 1.0]}})
    try:
        results = {}

        def run(name):
            results[name] = quadmr.simulate(model="decay-threads", integrator=name)

        threads = [threading.Thread(target=run, args=(n,)) for n in ("rk4", "cvode", "rk4")]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for r in results.values():
            assert r.status == "ok"
            np.testing.assert_allclose(r.y[-1], [np.exp(-1.0), np.exp(-2.0)], rtol=1e-6)
    finally:
        quadmr.unregister_model("decay-threads")


def test_two_threads_studying_into_one_folder_are_kept_apart(tmp_path):
    # Issue 37: the folder lock held between processes only; a thread's study into a
    # folder another thread of this process is writing into is refused like a second
    # process's, and the folder is free again once the first ends.
    results = []
    start = threading.Barrier(2)

    def run():
        start.wait()
        try:
            quadmr.study("stability", out=tmp_path, quick=True, progress=False)
            results.append("ok")
        except ValueError as e:
            results.append(str(e))

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results.count("ok") == 1, results
    refused = [r for r in results if r != "ok"]
    assert "another quadmr run is writing into it (locked)" in refused[0], results
    # The first ended: the folder is this process's again.
    assert quadmr.study("eigen", out=tmp_path, quick=True, progress=False) == tmp_path
