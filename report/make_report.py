#!/usr/bin/python3
"""Turn a quadmr results folder into one HTML page with figures beside it.

    /usr/bin/python3 report/make_report.py --results results --out report/out [--svg]

The entry point the C++ CLI (`quadmr report`) runs; the work is in the quadmr_report
package beside this file.
"""

import os
import signal
import sys


def _quiet_exit(signum, frame):
    # A signal while numpy/matplotlib load (a second or more): nothing written yet, so
    # end at once, without a KeyboardInterrupt traceback; page.main installs the real handler.
    os._exit(128 + signum)  # 130, 143, 129 (SIGHUP), 131 (SIGQUIT), as quadmr (SPEC 6.5)


for _s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT):
    signal.signal(_s, _quiet_exit)
signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT])

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from quadmr_report.page import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
