"""Ctrl-C in Python (issue 37, item 3): SIGINT during quadmr.simulate, quadmr.study and
quadmr.advise stops the run within 0.5 s (checked between steps, the GIL released as
before), raises KeyboardInterrupt, and a study's meta.json says "interrupted".

Each case runs in its own interpreter (a subprocess, so that the signal reaches no
pytest machinery): it prints when it starts the call, the test sends SIGINT 0.5 s
later, the child prints the CLOCK_MONOTONIC time at which KeyboardInterrupt reached it
(the same clock as this process's time.monotonic()), and the test asserts the latency.
Every run here would take far longer than the test (tens of seconds at least), so
"finished" instead of the interrupt is a failure."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# The bound plus slack for a loaded (2-core, shared) machine: the child must also
# be scheduled to print.  The bound is on the run's reaction, not on speed.
LATENCY_S = 0.5
SLACK_S = 1.0

CHILD = textwrap.dedent("""
    import sys, time
    import quadmr
    call = {call}
    print("calling", flush=True)
    try:
        call()
    except KeyboardInterrupt:
        print("KeyboardInterrupt at", repr(time.monotonic()), flush=True)
        raise
    print("finished", flush=True)
""")

CASES = {
    # rk4 at h = 2e-6 over 200 s of the quadrotor: 1e8 steps, minutes.
    "simulate": 'lambda: quadmr.simulate(model="quadrotor", integrator={{"name": "rk4", "h": 2e-6}}, '
                't_final=200.0, output_dt=1.0)',
    # The full (not --quick) work-precision study: minutes.
    "study": 'lambda: quadmr.study("work-precision", out={out!r}, progress=False)',
    # A target that takes the whole 600 s budget to chase.
    "advise": 'lambda: quadmr.advise("quadrotor", 1e-9, budget=600, out={out!r}, progress=False)',
}


def run_and_interrupt(call, tmp_path):
    script = CHILD.format(call=call)
    import quadmr  # the child imports the same package, whatever the working folder
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(pathlib.Path(quadmr.__file__).resolve().parents[1]), os.environ.get("PYTHONPATH", "")]))
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    first = p.stdout.readline()
    assert first.strip() == "calling", first + p.stderr.read()
    time.sleep(0.5)
    assert p.poll() is None, "the run ended before the signal: " + p.stderr.read()
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        pytest.fail("still running 30 s after SIGINT:\n" + err[-2000:])
    return p.returncode, out, err, sent


@pytest.mark.parametrize("what", sorted(CASES))
def test_sigint_stops_the_run_within_half_a_second_and_raises_keyboard_interrupt(what, tmp_path):
    out_dir = tmp_path / "results"
    code, out, err, sent = run_and_interrupt(CASES[what].format(out=str(out_dir)), tmp_path)
    assert "finished" not in out, out
    lines = [l for l in out.splitlines() if l.startswith("KeyboardInterrupt at")]
    assert lines, f"no KeyboardInterrupt (exit {code}):\n{out}\n{err[-2000:]}"
    latency = float(lines[0].split()[-1]) - sent
    assert 0 <= latency < LATENCY_S + SLACK_S, f"{what}: stopped {latency:.3f} s after SIGINT"
    # The uncaught KeyboardInterrupt: a traceback, and Python's exit by SIGINT.
    assert "KeyboardInterrupt" in err, err[-2000:]
    assert code == -signal.SIGINT, (code, err[-2000:])
    if what == "study":
        meta = json.loads((out_dir / "work-precision" / "meta.json").read_text())
        assert meta["status"] == "interrupted", meta
        assert meta["signal"] == "SIGINT", meta
    if what == "advise":
        meta = json.loads((out_dir / "advise" / "meta.json").read_text())
        assert meta["status"] == "interrupted", meta


def test_python_sigint_handler_is_restored_after_a_run():
    # After a run (interrupted or not), Ctrl-C is Python's again: a handler set before the
    # call is the one in place after it.
    import quadmr

    seen = []
    previous = signal.signal(signal.SIGINT, lambda s, f: seen.append(s))
    try:
        quadmr.simulate(model="linear2", t_final=0.1)
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)  # the handler runs at the next bytecode boundary
        assert seen == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, previous)
