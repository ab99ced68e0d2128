"""Where the page prints a verdict, is its metric named and its RHS-equivalent counterpart
beside it?  (Our targets: one metric per verdict, named; every verdict in wall time and in
RHS equivalents.)  Used by test_verdicts.py on the synthetic page.

A *block* is a paragraph, a list item or a table row of a section.  A block holds a verdict
when it says who wins, ties, pays or survives (VERDICT).  Its metric is named when the block,
or for a table row its table's header, names one (METRIC).  Its RHS counterpart is there
when the block names RHS equivalents (RHS) and, for a table row, the cells under every
header that names them are not empty.
"""

import html
import re
from html.parser import HTMLParser

VERDICT = re.compile(r"\b(wins?|winner|beats|ties?|loses|loss|pays|survives?)\b", re.I)
# Error metrics, and the stability claim's own (hmax, the linear2 region's area).
METRIC = re.compile(r"e_pos|global (state )?error|\berror\b|hmax|\bregion\b", re.I)
RHS = re.compile(r"\bRHS\b")
STABILITY = re.compile(r"hmax|\bregion\b|stability", re.I)


class _Blocks(HTMLParser):
    """(section id, kind, text, header texts, cell texts) of every p, li and table row."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.section, self.out = "", []
        self.stack = []          # open p / li buffers
        self.header, self.row, self.cell = [], None, None
        self.in_head = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "h2" and a.get("id"):
            self.section = a["id"]
        elif tag in ("p", "li"):
            self.stack.append([tag, ""])
        elif tag == "table":
            self.header = []
        elif tag == "thead":
            self.in_head = True
        elif tag == "tr":
            self.row = []
        elif tag in ("td", "th"):
            self.cell = ""

    def handle_endtag(self, tag):
        if tag in ("p", "li") and self.stack and self.stack[-1][0] == tag:
            kind, text = self.stack.pop()
            self.out.append((self.section, kind, text.strip(), [], []))
            if self.stack:
                self.stack[-1][1] += text
        elif tag == "thead":
            self.in_head = False
        elif tag in ("td", "th") and self.cell is not None and self.row is not None:
            self.row.append(self.cell.strip())
            self.cell = None
        elif tag == "tr" and self.row is not None:
            if self.in_head:
                self.header = self.row
            elif self.row:
                self.out.append((self.section, "tr", " | ".join(self.row), list(self.header), self.row))
            self.row = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data
        elif self.stack:
            self.stack[-1][1] += data


def blocks(page):
    p = _Blocks()
    p.feed(page)
    return p.out


def audit(page, sections, need_rhs=True):
    """[(section, problem, text)] for every block of `sections` that holds a verdict without its
    metric named, or (need_rhs) without its RHS-equivalent counterpart."""
    problems = []
    for sec, kind, text, header, cells in blocks(page):
        if sec not in sections or not VERDICT.search(text):
            continue
        head = " ".join(header)
        if not (METRIC.search(text) or METRIC.search(head)):
            problems.append((sec, "no metric", text))
        if not need_rhs or STABILITY.search(text) or STABILITY.search(head):
            continue  # the stability claim is no cost verdict: it has no RHS-equivalent counterpart
        if kind == "tr":
            rhs_cols = [i for i, h in enumerate(header) if RHS.search(h)]
            # A row that holds a verdict in a table without an RHS column, or with an empty one.
            if not rhs_cols and not RHS.search(text):
                problems.append((sec, "no RHS counterpart", text))
            elif rhs_cols and any(i < len(cells) and cells[i] in ("", "–") for i in rhs_cols) \
                    and len(cells) == len(header):
                problems.append((sec, "empty RHS counterpart", text))
        elif not RHS.search(text):
            problems.append((sec, "no RHS counterpart", text))
    return problems


def text_of(fragment):
    return html.unescape(re.sub(r"<[^>]+>", "", fragment))
