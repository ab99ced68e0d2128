"""quadmr's report generator: a results folder in, one HTML page with figures out.

    /usr/bin/python3 report/make_report.py --results results --out report/out

Reads results/<study>/ as SPEC 6.3 lists them and the paper's published numbers from
report/paper_data.json.  Layout:

  common      state names, units, strategy names, sort keys, numeric helpers
  loading     the results folder and its CSV/JSON files (Table, Results, ResultProblem)
  markup      HTML fragments (escaping, tables, number formatting)
  plotting    matplotlib helpers shared by the sections
  stats       Welch's test (scipy.stats), Pareto fronts, SPEC 3's tie rule
  core        Section and Report: a part that fails becomes a note, not a crash
  page        the sections in order, the HTML page, build(), the command line
  sections/   one module per section of the page
"""

import sys

try:
    import matplotlib
    matplotlib.use("Agg")  # before any pyplot import: the report runs without a display
    import numpy  # noqa: F401
    import scipy.stats  # noqa: F401
except ImportError as exc:  # the python3 first on PATH may lack them
    sys.exit("make_report: %s; run with /usr/bin/python3 (Debian's python3-matplotlib, python3-numpy "
             "and python3-scipy, installed by scripts/install-deps.sh)" % exc)
