"""A page section and the report being built: a part that fails becomes a note in its
section (and one line on stderr), never the end of the page."""

import html
import os
import re
import shutil
import sys

import matplotlib.pyplot as plt

from .common import RUN
from .loading import ResultProblem
from .markup import Raw, esc, para


class Section:
    def __init__(self, sid, title):
        self.sid = sid
        self.title = title
        self.parts = []
        self._shown = set()

    def add(self, *fragments):
        self.parts.extend(fragments)

    def problem(self, message):
        # Several parts of one section often miss the same folder: say it once.
        if message not in self._shown:
            self._shown.add(message)
            self.add(para(message, "missing"))


class Report:
    def __init__(self, results, out, paper, svg=False, strict=False, appendix=()):
        self.results = results
        self.out = out
        self.paper = paper
        self.svg = svg
        self.strict = strict
        self.sections = []
        self.facts = {}  # numbers each section found, compared with the paper at the end
        self._warned = set()
        self._names = set()
        self.appendix_rules = [re.compile(p + "$") for p in appendix]
        self.appendix_figures = {}  # section id -> figure fragments drawn on the appendix page
        self.appendix_subsections = {}  # section id -> [(title, html)] moved there by the page
        self.current = None  # the section whose parts are running

    def warn(self, line):
        if line not in self._warned:
            self._warned.add(line)
            print("make_report: " + line, file=sys.stderr)

    def section(self, sid, title, intro, parts):
        sec = Section(sid, title)
        if intro:
            sec.add(para(intro))
        for part in parts:
            self.attempt(sec, part)
        self.sections.append(sec)
        return sec

    def attempt(self, sec, part):
        self.current = sec
        try:
            part(self, sec)
        except ResultProblem as exc:
            self.problem(sec, exc)
        except Exception as exc:  # a malformed file must not cost the whole page
            if self.strict:
                raise
            msg = "could not draw %s (%s: %s)" % (part.__name__.replace("part_", ""), type(exc).__name__, exc)
            if sec.sid in RUN:
                msg += "; check results/%s or rerun `%s`" % (sec.sid, RUN[sec.sid])
            sec.problem(msg)
            self.warn(msg)
        finally:
            plt.close("all")

    def problem(self, sec, exc):
        sec.problem(exc.advice())
        self.warn(exc.advice())

    def json_or_note(self, sec, study, name):
        """A JSON file the part can do without: {} and a note when it is missing."""
        try:
            obj = self.results.json(study, name)
            return obj if isinstance(obj, dict) else {}
        except ResultProblem as exc:
            self.problem(sec, exc)
            return {}

    def raw_link(self, study, name=""):
        """A link to a results file (the page links raw data, it does not paste it).  The file
        is copied to out/data/<study>/ and linked relative to the page, so the links still
        work when out/ is copied elsewhere."""
        src = self.results.path(study, name)
        label = "%s/%s" % (study, name) if name else study + "/"
        rel = "data/" + label
        dest = os.path.join(self.out, "data", study, name)
        try:
            if os.path.isdir(src):
                for f in sorted(os.listdir(src)):
                    if os.path.isfile(os.path.join(src, f)):
                        os.makedirs(dest, exist_ok=True)
                        shutil.copy2(os.path.join(src, f), os.path.join(dest, f))
            elif os.path.isfile(src):
                os.makedirs(os.path.dirname(dest), exist_ok=True)
                shutil.copy2(src, dest)
        except OSError as exc:
            self.warn("could not copy %s beside the page (%s)" % (src, exc))
        return Raw('<a href="%s"><code>%s</code></a>' % (html.escape(rel), esc(label)))

    def figure(self, fig, name, caption, appendix=False):
        """The figure saved beside the page; its HTML, or with appendix=True an empty
        fragment, the figure going to the appendix under its section's name."""
        base = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
        stem, n = base, 2
        while stem in self._names:
            stem, n = "%s_%d" % (base, n), n + 1
        self._names.add(stem)
        fig.savefig(os.path.join(self.out, stem + ".png"), dpi=110, bbox_inches="tight")
        link = ""
        if self.svg:
            fig.savefig(os.path.join(self.out, stem + ".svg"), bbox_inches="tight")
            link = ' (<a href="%s.svg">SVG</a>)' % stem
        plt.close(fig)
        html_fig = Raw('<figure id="fig-%s"><img src="%s.png" alt="%s" loading="lazy"><figcaption>%s%s</figcaption>'
                       '</figure>' % (stem, stem, esc(caption), esc(caption), link))
        if appendix or any(r.match(stem) for r in self.appendix_rules):
            sid = self.current.sid if self.current is not None else "other"
            self.appendix_figures.setdefault(sid, []).append(html_fig)
            return Raw("")
        return html_fig
