#!/usr/bin/python3
"""SIGINT and SIGTERM end make_report.py at once (issue 26): exit 130/143, one line, no
traceback, the old page kept whole and no temporary left (pages and figures are written
under a temporary name and renamed, SPEC 6.5).  With QUADMR_CLI set (ctest), the same
through `quadmr report`, which forwards the signal to the report and waits for it."""

import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

from synthetic import synthetic_results

HERE = os.path.dirname(os.path.abspath(__file__))
OLD_PAGE = "<html>the page of an earlier run</html>\n"


class SignalTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="quadmr_signals_")
        cls.results = os.path.join(cls.tmp, "results")
        synthetic_results(cls.results)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)

    def interrupt(self, command, out, signum, started):
        """Start `command`, signal it once the report is at work; (exit code, seconds from
        the signal to the exit, stderr)."""
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "index.html"), "w") as f:
            f.write(OLD_PAGE)
        proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        while not started() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        self.assertIsNone(proc.poll(), "the report ended before it was signalled")
        t0 = time.monotonic()
        proc.send_signal(signum)
        try:
            _, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            self.fail("still running 30 s after the signal")
        return proc.returncode, time.monotonic() - t0, err

    def check_out(self, out):
        with open(os.path.join(out, "index.html")) as f:
            self.assertEqual(f.read(), OLD_PAGE)  # the old page, whole: no half-written new one
        left = [f for _, _, fs in os.walk(out) for f in fs if ".partial-" in f]
        self.assertEqual(left, [])

    def test_sigterm_and_sigint_end_the_report_within_a_second(self):
        # 128 + the signal, SIGHUP and SIGQUIT too (issue 37: they ended with 143, "SIGTERM").
        for signum, code in ((signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129),
                             (signal.SIGQUIT, 131)):
            out = os.path.join(self.tmp, "out_%d" % signum)
            # At work: the first results file is copied beside the page (data/).
            rc, seconds, err = self.interrupt(
                ["/usr/bin/python3", os.path.join(HERE, "make_report.py"), "--results", self.results, "--out", out],
                out, signum, lambda: os.path.isdir(os.path.join(out, "data")))
            self.assertEqual(rc, code, err)
            # 1 s is the aim; the margin is for a loaded machine.
            self.assertLess(seconds, 2.0, err)
            self.assertNotIn("Traceback", err)
            self.assertEqual(err.strip().splitlines()[-1],
                             "make_report: interrupted (%s); the page was not written" % signal.Signals(signum).name)
            self.check_out(out)

    @unittest.skipUnless(os.environ.get("QUADMR_CLI"), "QUADMR_CLI (the built quadmr) not set")
    def test_quadmr_report_forwards_the_signal_and_waits_for_the_report(self):
        for signum, code in ((signal.SIGTERM, 143), (signal.SIGHUP, 129)):
            out = os.path.join(self.tmp, "cli_%d" % signum)
            rc, seconds, err = self.interrupt(
                [os.environ["QUADMR_CLI"], "report", "--results", self.results, "--out", out],
                out, signum, lambda: os.path.isdir(os.path.join(out, "data")))
            self.assertEqual(rc, code, err)
            self.assertLess(seconds, 2.0, err)
            self.assertNotIn("Traceback", err)
            self.check_out(out)
            time.sleep(0.5)  # had the report outlived quadmr, it would be writing now
            self.check_out(out)


if __name__ == "__main__":
    unittest.main()
