"""The sections in page order, the HTML page, build() and the command line."""

import argparse
import datetime
import json
import os
import re
import sys

from .common import HERE
from .core import Report
from .loading import Results
from .markup import esc
from .sections.appendix import part_appendix, part_appendix_figures
from .sections.bench import part_bench
from .sections.control import part_control_extras, part_control_main, part_control_ttest
from .sections.crossover import part_crossover
from .sections.differ import part_differ
from .sections.eigen import part_eigenvalues, part_participation, part_partitions, part_suggested
from .sections.findings import part_findings
from .sections.overview import part_overview
from .sections.scale import part_scale, part_scale_precision
from .sections.speedup import part_speedup
from .sections.stability import part_hmax, part_region, part_rho
from .sections.table2 import part_table2, part_table2_search
from .sections.work_precision import part_pareto_file, part_work_precision
from .sections.worst_variable import part_mae, part_trajectory


SECTIONS = [
    ("overview", "Results folder", "", [part_overview]),
    ("table2", "Table 2: multirate Euler against RK4",
     "The paper's rule (SPEC 4.2): for each strategy at m = 2 the largest H with e_pos < 10 %, then (H, 2), "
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
     "tolerances, its error against the exact reference (CVODE at 1e-12; e_pos and the global state error, SPEC 3) "
     "against wall time and RHS evaluations.", [part_work_precision, part_pareto_file]),
    ("stability", "Stability (beyond the paper)",
     "Spectral radius of one macro step of each multirate strategy on the linearised closed loop; the paper "
     "claims forward has the largest stability region.", [part_rho, part_hmax, part_region]),
    ("crossover", "Where multirate pays (quadrotor with rotor dynamics)",
     "SPEC 4.8: on quadrotor-rotors, as the rotor time constant tau_m shrinks from 0.05 s to 0.5 ms and "
     "the scale separation grows, the cheapest single-rate and multirate methods at equal accuracy (errors "
     "against CVODE at 1e-12, SPEC 3's tie rule).", [part_crossover]),
    ("control", "Control application (Figs. 5 and 6)",
     "SPEC 5's in-process stand-in for the paper's Gazebo experiment: x step, latency-delayed 15 Hz pose, "
     "40 Hz P loop, with and without the multirate predictor.", [part_control_main, part_control_ttest, part_control_extras]),
    ("scale", "Scale: a swarm of N vehicles",
     "The swarm of SPEC 1.7 from one vehicle to many: where dense stops, which solver is cheapest at each N, "
     "and whether the cost per vehicle stays flat.", [part_scale, part_scale_precision]),
    ("bench", "Benchmarks", "Google Benchmark results: per-call costs, overhead against the RHS-evaluation "
     "limit, and peers.", [part_bench]),
    ("appendix", "Appendix: configuration, versions, machine", "", [part_appendix, part_appendix_figures]),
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


def render_section(s):
    body = "".join(esc(p) for p in s.parts)
    body, subs = with_subsection_ids(s.sid, body)
    if not s.parts:  # a heading with nothing under it reads as a bug
        body = '<p class="missing">Nothing to show: this section produced no content.</p>'
    toc = '<li><a href="#%s">%s</a>%s</li>' % (s.sid, esc(s.title), "<ul>%s</ul>" % "".join(
        '<li><a href="#%s">%s</a></li>' % (hid, title) for hid, title in subs) if subs else "")
    return '<section><h2 id="%s">%s</h2>%s</section>' % (s.sid, esc(s.title), body), toc


def render(rep):
    by_id = {s.sid: s for s in rep.sections}
    # The answer first (STYLE.md, SciMLBenchmarks pages), the evidence after, bookkeeping last.
    order = ["findings"] + [sid for sid, *_ in SECTIONS if sid not in ("overview", "appendix")]
    order += ["differ", "overview", "appendix"]
    rendered = [render_section(by_id[i]) for i in order if i in by_id]
    toc = "".join(t for _, t in rendered)
    # The answer opens the page, above the contents; the evidence follows the contents.
    first = 1 if rendered and "findings" in by_id else 0
    answer = "".join(b for b, _ in rendered[:first])
    body = "".join(b for b, _ in rendered[first:])
    title = rep.paper["source"]["title"]
    return ("<!DOCTYPE html><html lang=en><head><meta charset=utf-8>"
            "<meta name=viewport content=\"width=device-width, initial-scale=1\"><title>quadmr report</title>"
            "<style>%s</style></head><body><h1>quadmr: %s, reproduced</h1>"
            "<p class=note>Generated %s from <code>%s</code>. Paper values are the paper's published numbers "
            "(report/paper_data.json), labelled as the paper's; everything else is computed from the results "
            "files.</p>%s<nav><h2>Contents</h2><ul class=toc>%s</ul></nav>%s</body></html>\n" % (
                CSS, esc(title), datetime.datetime.now().isoformat(timespec="seconds"),
                esc(os.path.abspath(rep.results.root)), answer, toc, body))


def build(results_dir, out_dir, svg=False, strict=False):
    with open(os.path.join(HERE, "paper_data.json")) as f:
        paper = json.load(f)
    os.makedirs(out_dir, exist_ok=True)
    rep = Report(Results(results_dir), out_dir, paper, svg, strict)
    if not os.path.isdir(results_dir):
        rep.warn("results folder %s does not exist: run `build/quadmr study all --out %s`" % (results_dir, results_dir))
    for sid, title, intro, parts in SECTIONS:
        rep.section(sid, title, intro, parts)
    rep.section("findings", "What we found", "The answers, each generated from a number in the sections "
                "below.", [part_findings])
    rep.section("differ", "Where we differ from the paper",
                "Each row compares one published number with ours; the comment is generated from the numbers.",
                [part_differ])
    path = os.path.join(out_dir, "index.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write(render(rep))
    return path, rep


def main(argv=None):
    ap = argparse.ArgumentParser(description="Build the quadmr HTML report from a results folder.")
    ap.add_argument("--results", default="results", help="results folder (default: results)")
    ap.add_argument("--out", default=os.path.join("report", "out"), help="output folder (default: report/out)")
    ap.add_argument("--svg", action="store_true", help="also write every figure as SVG")
    ap.add_argument("--strict", action="store_true", help="raise on unexpected errors instead of noting them (for tests)")
    args = ap.parse_args(argv)
    try:
        path, _ = build(args.results, args.out, args.svg, args.strict)
    except OSError as exc:
        print("make_report: %s" % exc, file=sys.stderr)
        return 1
    print("report written to %s" % path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
