"""Section "Appendix": meta.json of every study and the commands to reproduce."""

import os

from ..common import RUN
from ..markup import Raw, esc, fmt, html_table, para, tag


def part_appendix(rep, sec):
    rows = []
    for study in RUN:
        meta = rep.results.optional(rep.results.json, study, "meta.json")
        if isinstance(meta, dict):
            build = meta.get("build") if isinstance(meta.get("build"), dict) else meta
            rows.append([study, str(meta.get("status", "")), str(build.get("git_hash", build.get("git", ""))),
                         str(build.get("date", "")), str(build.get("compiler", "")),
                         str(build.get("sundials_version", "")), fmt(meta.get("wall_time_s", "")),
                         rep.raw_link(study, "meta.json")])
        elif os.path.isdir(rep.results.path(study)) and study != "bench":
            sec.add(para("%s/meta.json is missing: rerun `%s` to record the configuration." % (study, RUN[study]), "missing"))
    if rows:  # the files hold the whole configuration; the page links them (SciMLBenchmarks style)
        sec.add(tag("h3", "Each study's run"), html_table(
            ["study", "status", "git", "date", "compiler", "SUNDIALS", "wall time [s]", "configuration"], rows))
    cmds = ["scripts/install-deps.sh            # Debian packages (as root)",
            "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j",
            "build/quadmr study all --out %s" % rep.results.root]
    cmds += [c for s, c in RUN.items() if s == "bench"]
    cmds.append("build/quadmr report --results %s --out %s" % (rep.results.root, rep.out))
    sec.add(tag("h3", "Commands to reproduce"), Raw("<pre>%s</pre>" % esc("\n".join(cmds))))
    sec.add(para("The paper's numbers come from report/paper_data.json (machine: %s, %s %s)." % (
        rep.paper["machine"]["cpu"], rep.paper["machine"]["memory"], rep.paper["machine"]["kind"]), "note"))

