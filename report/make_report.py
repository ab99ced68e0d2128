#!/usr/bin/python3
"""Turn a quadmr results folder into one HTML page with figures beside it.

    /usr/bin/python3 report/make_report.py --results results --out report/out [--svg]

The entry point the C++ CLI (`quadmr report`) runs; the work is in the quadmr_report
package beside this file.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from quadmr_report.page import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
