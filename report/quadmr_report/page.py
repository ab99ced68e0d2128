"""The sections in page order, the HTML page, build() and the command line."""

import argparse
import datetime
import html
import json
import os
import re
import signal
import sys
import tempfile

from .common import CONTROL_PAGE, HERE
from .core import PENDING, Report, one_line, replace_atomically
from .loading import Results
from .markup import esc
from .sections.advice import part_advice
from .sections.appendix import part_appendix
from .sections.bench import part_bench
from .sections.control import part_control_extras, part_control_main, part_control_ttest
from .sections.crossover import part_crossover
from .sections.differ import part_differ
from .sections.eigen import part_eigenvalues, part_participation, part_partitions, part_suggested
from .sections.findings import part_findings
from .sections.fleet import part_fleet
from .sections.overview import part_overview
from .sections.scale import part_scale, part_scale_precision
from .sections.speedup import part_speedup
from .sections.stability import part_hmax, part_region, part_rho
from .sections.table2 import part_table2, part_table2_search
from .sections.work_precision import part_pareto_file, part_work_precision
from .sections.worst_variable import part_mae, part_trajectory


# Figures that do not earn their place on the main page (issue 22) go to the appendix page,
# matched by the name a section gives them: single-seed error traces, sweeps, per-run bars,
# the per-family control boxes of the predictor and eq. 4 families, and the by-RHS and
# second-scenario work-precision grids (the main page keeps wall time on scenario step).
APPENDIX_PAGE = "appendix.html"
APPENDIX_FIGURES = (r"control_predictor", r"control_eq4", r"control_sweep_.*", r"control_error_.*",
                    r"bench_runs", r"work_precision_.*_rhs_evals", r"work_precision_(?!step_|all_).*")

# Whole subsections (by section id and <h3> title) that go to the appendix page: the control
# study's per-family sweeps (latency, rate, missions, loops, vehicles, ...) behind its answer
# (its own page keeps the answer, the paper's sweep, the test, the predictors and their cost);
# the benchmark table, one row per benchmark (128 in a full run), behind the bench ratios.
APPENDIX_SUBSECTIONS = (("control", r"Settings (?!predictors\b).*"),
                        ("bench", r"bench/bench\.json, one row per benchmark.*"))

# Sections on a page of their own, linked from the main page's contents and findings: the
# control application does not bear on the choice of integrator.
OWN_PAGES = {"control": CONTROL_PAGE}

# The main page's budget (kept by test_budget.py on the stored results).
MAIN_HTML_BUDGET = 150 * 1024
MAIN_IMAGES_BUDGET = 2.5 * 1024 * 1024

SECTIONS = [
    ("overview", "Results folder", "", [part_overview]),
    ("table2", "Table 2: multirate Euler against RK4",
     "The paper's rule: for each strategy at m = 2 the largest H with e_pos < 10 %, then (H, 2), "
     "(H, 4), (H/2, 2), (H/2, 4). Errors against RK4 at h = 0.001 (the paper's reference) and against CVODE "
     "at 1e-12.", [part_table2, part_table2_search]),
    ("eigen", "Eigen-analysis and partitions (Fig. 2)",
     "Eigenvalues of the closed-loop Jacobian along the trajectory, which modes each state takes part in, "
     "and how the registered partitions compare.", [part_eigenvalues, part_participation, part_partitions, part_suggested]),
    ("worst-variable", "Worst variable (Fig. 3)",
     "MAE of the min-max normalised states for the configuration the study ran (named under the figure), and the worst state's trajectory.",
     [part_mae, part_trajectory]),
    ("speedup", "Speed-up (Fig. 4)",
     "RK4 at h = 0.001 against mr-euler-forward with fast step 0.001 and m = 4.", [part_speedup]),
    ("work-precision", "Work-precision (beyond the paper)",
     "Which integrator is cheapest at the accuracy you need: every integrator over a sweep of steps or "
     "tolerances, its error against the exact reference (CVODE at 1e-12; e_pos and the global state error) "
     "against wall time and RHS evaluations.", [part_work_precision, part_pareto_file]),
    ("stability", "Stability (beyond the paper)",
     "Spectral radius of one macro step of each multirate strategy on the linearised closed loop; the paper "
     "claims forward has the largest stability region.", [part_rho, part_hmax, part_region]),
    ("crossover", "Where multirate pays (quadrotor with rotor dynamics)",
     "On quadrotor-rotors, as the rotor time constant tau_m shrinks (SPEC 4.8: 0.072 s to 0.1 ms) and "
     "the scale separation grows, the cheapest single-rate and multirate methods at equal accuracy in e_pos and "
     "in the global state error (against CVODE at 1e-12), in wall time and in RHS equivalents; a winner only "
     "beyond the tie rule.", [part_crossover]),
    ("control", "Control application (Figs. 5 and 6)",
     "An in-process stand-in for the paper's Gazebo experiment: x step, latency-delayed 15 Hz pose, "
     "40 Hz P loop, with and without the multirate predictor.", [part_control_main, part_control_ttest, part_control_extras]),
    ("scale", "Scale: a swarm of N vehicles",
     "The swarm of quadrotors from one vehicle to many: where dense stops, which solver is cheapest at equal accuracy, "
     "and whether the cost per vehicle stays flat.", [part_scale, part_scale_precision]),
    ("fleet", "Fleets: few vehicles manoeuvre",
     "The swarm where a fraction of the vehicles fly a manoeuvre and the rest hover (SPEC 1.8): mr-fleet, a "
     "multirate method by vehicle, against the batched single-rate lines at equal accuracy, and the batched "
     "kernels' cost per vehicle-step from 10^2 to 10^5 vehicles.", [part_fleet]),
    ("bench", "Benchmarks", "Google Benchmark results: per-call costs, overhead against the RHS-evaluation "
     "limit, and peers.", [part_bench]),
    ("appendix", "Appendix: configuration, versions, machine", "", [part_appendix]),
]

CSS = """
body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}table.wide{font-size:.8em}table.kv td:first-child{font-weight:bold}
tr.hl{background:#fff4d6}tr.failed{background:#fde0e0}.bad{color:#c00;font-weight:bold}
p.missing{background:#fde0e0;border-left:4px solid #c00;padding:.5em}
p.finding{background:#e6f2e6;border-left:4px solid #393;padding:.5em}
p.note{color:#555;font-size:.9em}figure{margin:1em 0}img{max-width:100%}
figcaption{font-size:.9em;color:#444}pre{background:#f6f6f6;padding:.6em;overflow-x:auto}
details{margin:.5em 0}summary{cursor:pointer;color:#225}
table{display:block;overflow-x:auto;max-width:100%}body{overflow-wrap:anywhere}
ul.toc{columns:2}ul.toc>li{break-inside:avoid}ul.toc ul{font-size:.9em;margin:.1em 0}
"""


def with_subsection_ids(sid, body):
    """Give each <h3> of a section an id; returns (body, [(id, title html)]) for the contents."""
    subs = []

    def name(m):
        hid = "%s-%d" % (sid, len(subs) + 1)
        subs.append((hid, m.group(1)))
        return '<h3 id="%s">%s</h3>' % (hid, m.group(1))
    return re.sub(r"<h3>(.*?)</h3>", name, body), subs


def split_appendix(rep, sid, body):
    """Move the subsections APPENDIX_SUBSECTIONS names to the appendix page; returns the rest."""
    rules = [re.compile(t) for i, t in APPENDIX_SUBSECTIONS if i == sid]
    if not rules:
        return body
    keep = []
    for chunk in re.split(r"(?=<h3>)", body):
        m = re.match(r"<h3>(.*?)</h3>", chunk)
        if m and any(r.match(html.unescape(m.group(1))) for r in rules):
            rep.appendix_subsections.setdefault(sid, []).append((html.unescape(m.group(1)), chunk))
        else:
            keep.append(chunk)
    return "".join(keep)


def render_section(s, rep=None):
    body = "".join(esc(p) for p in s.parts)
    if rep is not None:
        body = split_appendix(rep, s.sid, body)
    body, subs = with_subsection_ids(s.sid, body)
    if not s.parts:  # a heading with nothing under it reads as a bug
        body = '<p class="missing">Nothing to show: this section produced no content.</p>'
    toc = '<li><a href="#%s">%s</a>%s</li>' % (s.sid, esc(s.title), "<ul>%s</ul>" % "".join(
        '<li><a href="#%s">%s</a></li>' % (hid, title) for hid, title in subs) if subs else "")
    return '<section><h2 id="%s">%s</h2>%s</section>' % (s.sid, esc(s.title), body), toc


ANSWER = ("advice", "findings")  # above the contents: the answer first


def appendix_note(rep, sid):
    n = len(rep.appendix_figures.get(sid, []))
    subs = [t for t, _ in rep.appendix_subsections.get(sid, [])]
    if not n and not subs:
        return ""
    what = []
    if subs:
        what.append("the subsections %s" % ", ".join(subs))
    if n:
        what.append("%d more figure%s (details, single seeds, sweeps)" % (n, "" if n == 1 else "s"))
    return '<p class=note>On the <a href="%s#%s">appendix page</a>: %s.</p>' % (
        APPENDIX_PAGE, sid, esc(" and ".join(what)))


def page_html(title, css, head, body):
    return ("<!DOCTYPE html><html lang=en><head><meta charset=utf-8>"
            "<meta name=viewport content=\"width=device-width, initial-scale=1\"><title>%s</title>"
            "<style>%s</style></head><body>%s%s</body></html>\n" % (esc(title), css, head, body))


def render(rep):
    """The main page; the sections of OWN_PAGES go to rep.own_pages ({file name: html})."""
    by_id = {s.sid: s for s in rep.sections}
    # The answer first (STYLE.md, SciMLBenchmarks pages), the evidence after, bookkeeping last.
    order = list(ANSWER) + [sid for sid, *_ in SECTIONS if sid not in ("overview", "appendix")]
    order += ["differ", "overview", "appendix"]
    rendered = []
    for i in order:
        if i in by_id:
            try:
                b, t = render_section(by_id[i], rep)
            except Exception as exc:  # one section's HTML must not cost the page
                if rep.strict:
                    raise
                s = by_id[i]
                msg = one_line("could not render this section (%s: %s)" % (type(exc).__name__, exc), 300)
                rep.warn("%s: %s" % (s.sid, msg))
                b = '<section><h2 id="%s">%s</h2><p class="missing">%s</p></section>' % (s.sid, esc(s.title), esc(msg))
                t = '<li><a href="#%s">%s</a></li>' % (s.sid, esc(s.title))
            note = appendix_note(rep, i)
            rendered.append((i, b[:-len("</section>")] + note + "</section>" if note else b, t))
    rep.own_pages = {OWN_PAGES[sid]: render_own_page(rep, by_id[sid], b) for sid, b, _ in rendered if sid in OWN_PAGES}
    toc = "".join(own_page_entry(by_id[sid]) if sid in OWN_PAGES else t for sid, _, t in rendered if sid not in ANSWER)
    answer = "".join(b for sid, b, _ in rendered if sid in ANSWER)
    body = "".join(b for sid, b, _ in rendered if sid not in ANSWER and sid not in OWN_PAGES)
    title = rep.paper["source"]["title"]
    appendix_link = (' Further figures and tables: <a href="%s">appendix page</a>.' % APPENDIX_PAGE
                     if rep.appendix_figures or rep.appendix_subsections else "")
    appendix_link += "".join(' %s: <a href="%s">a page of its own</a>.' % (esc(by_id[sid].title), name)
                             for sid, name in OWN_PAGES.items() if name in rep.own_pages)
    head = ("<h1>quadmr: %s, reproduced</h1><p class=note>Generated %s. Paper values are the paper's "
            "published numbers, labelled as the paper's; everything else is computed from the results "
            "files, which are linked beside each section.%s</p>" % (
                esc(title), datetime.datetime.now().isoformat(timespec="seconds"), appendix_link))
    return page_html("quadmr report", CSS, head, "%s<nav><h2>Contents</h2><ul class=toc>%s</ul></nav>%s" % (
        answer, toc, body))


def own_page_entry(s):
    """The contents' entry of a section on a page of its own."""
    return '<li><a href="%s">%s</a> (a page of its own)</li>' % (OWN_PAGES[s.sid], esc(s.title))


def render_own_page(rep, s, body):
    head = ('<h1>quadmr report: %s</h1><p class=note>A page of its own, linked from the <a href="index.html">main '
            'page</a>\'s findings: it does not bear on the choice of integrator.</p>' % esc(s.title))
    return page_html("quadmr report: %s" % s.title, CSS, head, body)


def render_appendix(rep):
    """The figures that do not earn a place on the main page, by section, with their captions."""
    titles = {s.sid: s.title for s in rep.sections}
    parts = []
    for sid in [s.sid for s in rep.sections]:
        subs = "".join(chunk for _, chunk in rep.appendix_subsections.get(sid, []))
        figs = "".join(esc(f) for f in rep.appendix_figures.get(sid, []))
        if subs or figs:
            parts.append('<section><h2 id="%s">%s</h2>%s%s</section>' % (esc(sid), esc(titles.get(sid, sid)), subs, figs))
    head = ('<h1>quadmr report: appendix</h1><p class=note>Figures and tables moved off the <a href="index.html">main '
            'page</a>: single-seed traces, parameter sweeps, per-run details and the full benchmark table behind its '
            'findings.</p>')
    return page_html("quadmr report: appendix", CSS, head, "".join(parts))


def write_text(path, text):
    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
    replace_atomically(path, write)


class BadOut(Exception):
    """--out cannot hold the page: one line naming --out (not the results)."""


def check_out(out_dir):
    """The output folder exists (created) and takes a file, checked before any work."""
    if not out_dir:
        raise BadOut("--out: must name a folder (got an empty path)")
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise BadOut("--out %s: is not a folder" % out_dir)
    try:
        os.makedirs(out_dir, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise BadOut("--out %s: cannot write there (%s)" % (out_dir, exc.strerror or exc))


def build(results_dir, out_dir, svg=False, strict=False):
    with open(os.path.join(HERE, "paper_data.json")) as f:
        paper = json.load(f)
    check_out(out_dir)
    rep = Report(Results(results_dir), out_dir, paper, svg, strict, appendix=APPENDIX_FIGURES)
    if not os.path.isdir(results_dir):
        rep.warn("results folder %s does not exist: run `build/quadmr study all --out %s`" % (results_dir, results_dir))
    rep.section("advice", "Use this when", "The recommended integrator per model and accuracy, at equal "
                "accuracy, generated from the results; the sections below hold the evidence.", [part_advice])
    for sid, title, intro, parts in SECTIONS:
        rep.section(sid, title, intro, parts)
    rep.section("findings", "What we found", "The answers, each generated from a number in the sections "
                "below.", [part_findings])
    rep.section("differ", "Where we differ from the paper",
                "Each row compares one published number with ours; the comment is generated from the numbers.",
                [part_differ])
    path = os.path.join(out_dir, "index.html")
    # Each page under a temporary name, renamed when complete (SPEC 6.5).
    write_text(path, render(rep))
    for sid, name in OWN_PAGES.items():
        if name in rep.own_pages:
            write_text(os.path.join(out_dir, name), rep.own_pages[name])
        elif os.path.exists(os.path.join(out_dir, name)):
            os.remove(os.path.join(out_dir, name))
    appendix = os.path.join(out_dir, APPENDIX_PAGE)
    if rep.appendix_figures or rep.appendix_subsections:
        write_text(appendix, render_appendix(rep))
    elif os.path.exists(appendix):
        os.remove(appendix)
    return path, rep


# 128 + the signal, as quadmr itself (SPEC 6.5): SIGINT 130, SIGTERM 143, SIGHUP 129,
# SIGQUIT 131 (issue 37: SIGHUP and SIGQUIT ended with 143 and "SIGTERM").
SIGNALS = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129, signal.SIGQUIT: 131}


def on_signal(signum, frame):
    """Remove the temporaries being written and end at once: no traceback, and the old
    page (or none) stays, never half of a new one.  os._exit, not an exception: the
    sections catch exceptions to turn them into notes."""
    for tmp in list(PENDING):
        try:
            os.remove(tmp)
        except OSError:
            pass
    name = signal.Signals(signum).name if signum in SIGNALS else "signal %d" % signum
    msg = "make_report: interrupted (%s); the page was not written\n" % name
    try:
        os.write(2, msg.encode())
    except OSError:
        pass
    os._exit(SIGNALS.get(signum, 143))


def handle_signals():
    # A parent may have blocked them (a C++ program that waits for signals in a thread):
    # unblock, or the report would ignore SIGTERM until it ends.
    signal.pthread_sigmask(signal.SIG_UNBLOCK, list(SIGNALS))
    for s in SIGNALS:
        signal.signal(s, on_signal)


def main(argv=None):
    handle_signals()
    ap = argparse.ArgumentParser(description="Build the quadmr HTML report from a results folder.")
    ap.add_argument("--results", default="results", help="results folder (default: results)")
    ap.add_argument("--out", default=os.path.join("report", "out"), help="output folder (default: report/out)")
    ap.add_argument("--svg", action="store_true", help="also write every figure as SVG")
    ap.add_argument("--strict", action="store_true", help="raise on unexpected errors instead of noting them (for tests)")
    args = ap.parse_args(argv)
    try:
        path, rep = build(args.results, args.out, args.svg, args.strict)
    except BadOut as exc:
        print("make_report: %s" % one_line(exc), file=sys.stderr)
        return 2
    except OSError as exc:
        print("make_report: %s" % one_line(exc), file=sys.stderr)
        return 1
    except Exception as exc:  # never a traceback for a user (--strict is for the tests)
        if args.strict:
            raise
        print("make_report: internal error (%s: %s)" % (type(exc).__name__, one_line(exc, 200)), file=sys.stderr)
        return 1
    print("report written to %s" % path)
    if rep.unwritten:  # the page is there, but not every file it writes (exit 1, SPEC 6.5)
        print("make_report: %d file(s) could not be written: %s" % (
            len(rep.unwritten), one_line("; ".join(rep.unwritten), 400)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
