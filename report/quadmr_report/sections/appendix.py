"""Section "Appendix": meta.json of every study and the commands to reproduce."""

import os

from ..common import RUN
from ..markup import Raw, details, esc, json_html, para, tag


def part_appendix(rep, sec):
    for study in RUN:
        meta = rep.results.optional(rep.results.json, study, "meta.json")
        if meta is not None:
            sec.add(details("%s/meta.json" % study, json_html(meta)))
        elif os.path.isdir(rep.results.path(study)) and study != "bench":
            sec.add(para("%s/meta.json is missing: rerun `%s` to record the configuration." % (study, RUN[study]), "missing"))
    cmds = ["scripts/install-deps.sh            # Debian packages (as root)",
            "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j",
            "build/quadmr study all --out %s" % rep.results.root]
    cmds += [c for s, c in RUN.items() if s == "bench"]
    cmds.append("build/quadmr report --results %s --out %s" % (rep.results.root, rep.out))
    sec.add(tag("h3", "Commands to reproduce"), Raw("<pre>%s</pre>" % esc("\n".join(cmds))))
    sec.add(para("The paper's numbers come from report/paper_data.json (machine: %s, %s %s)." % (
        rep.paper["machine"]["cpu"], rep.paper["machine"]["memory"], rep.paper["machine"]["kind"]), "note"))
