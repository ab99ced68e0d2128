"""Section "Results folder": which studies ran, their status and wall time."""

import os

from ..common import RUN
from ..loading import find_key
from ..markup import Raw, esc, fmt, html_table, para, tag


def part_overview(rep, sec):
    rows = []
    for study, cmd in RUN.items():
        folder = rep.results.path(study)
        code = Raw("<code>%s</code>" % esc(cmd))
        if not os.path.isdir(folder):
            rows.append([study, tag("span", "missing", "bad"), "", "", code])
            continue
        meta = rep.results.meta(study)
        failed = rep.results.status(study)  # also a missing, unreadable or older meta.json (issue 26)
        wall = find_key(meta, ("wall_time_s", "wall_time", "wall_s", "elapsed_s"))
        rows.append([study, tag("span", failed, "bad") if failed else "ok", ", ".join(sorted(os.listdir(folder))),
                     fmt(wall) if wall is not None else "", code])
    sec.add(html_table(["study", "status", "files found", "wall time [s]", "command"], rows))
    ours = next((c for c in (find_key(rep.results.meta(s), ("cpu", "cpu_model", "processor", "machine"))
                             for s in RUN) if c), None)
    m = rep.paper["machine"]
    sec.add(para("Paper's machine: %s, %s %s. Ours: %s. Times are therefore compared as "
                 "ratios, not as absolute numbers." % (m["cpu"], m["memory"], m["kind"],
                                                        ours or "not recorded in meta.json")))
