"""HTML fragments: escaping, number formatting, tables."""

import html
import math
from collections import OrderedDict

from .common import to_float


class Raw(str):
    """HTML that must not be escaped again."""


def esc(text):
    return text if isinstance(text, Raw) else html.escape(str(text))


# Every number on the page goes through fmt (and pct, for fractions shown as percent):
# three significant digits unless a caller states fewer (an accuracy band, 1e-2); integers
# (counts, steps) whole; the paper's published numbers are quoted as published.
SIGNIFICANT = 3


def fmt(x, digits=SIGNIFICANT):
    """A number as text with `digits` significant digits; integers whole; '–' for none."""
    if x is None or x == "":
        return "–"
    if isinstance(x, bool):
        return "true" if x else "false"
    v = to_float(x)
    if math.isnan(v):
        return str(x) if isinstance(x, str) and x.lower() != "nan" else "nan"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if v == int(v) and abs(v) < 1e12:
        return str(int(v))
    return "%.*g" % (digits, v)


def signed(x, digits=SIGNIFICANT):
    """fmt with its sign always written ('+5.97', '-0.31'): a change, a reduction."""
    v = to_float(x)
    return ("+" if v > 0 else "") + fmt(x, digits)


def pct(frac, digits=SIGNIFICANT):
    """A fraction as percent, `digits` significant digits (0.0947 -> '9.47 %')."""
    v = to_float(frac)
    return "–" if math.isnan(v) else "%s %%" % fmt(100 * v, digits)


# The paper's published numbers are quoted as published (report/paper_data.json), not rounded.
PUBLISHED = 12


def published(x):
    """A number of the paper's, as the paper prints it (12.27, 251.9)."""
    return fmt(x, PUBLISHED)


def published_pct(frac):
    """A fraction of the paper's as percent, as the paper prints it (0.1227 -> '12.27 %')."""
    v = to_float(frac)
    return "–" if math.isnan(v) else "%s %%" % fmt(round(100 * v, 10), PUBLISHED)


def tag(name, inner, cls=None):
    return Raw("<%s%s>%s</%s>" % (name, ' class="%s"' % cls if cls else "", esc(inner), name))


def html_table(headers, rows, row_classes=None, cls=None):
    out = ['<table%s><thead><tr>' % (' class="%s"' % cls if cls else "")]
    out += ["<th>%s</th>" % esc(h) for h in headers]
    out.append("</tr></thead><tbody>")
    for i, row in enumerate(rows):
        rc = row_classes[i] if row_classes else None
        out.append("<tr%s>" % (' class="%s"' % rc if rc else ""))
        out += ["<td>%s</td>" % esc(c) for c in row]
        out.append("</tr>")
    out.append("</tbody></table>")
    return Raw("".join(out))


def table_html(tbl, max_rows=300, row_classes=None):
    """Any Table as HTML, numbers shortened; long files are cut with a note."""
    rows = [[fmt(v) if tbl.is_numeric(c) else v for c, v in zip(tbl.columns, vals)]
            for vals in zip(*tbl.data.values())]
    note = ""
    if len(rows) > max_rows:
        note = "<p class=note>First %d of %d rows; the whole file is %s.</p>" % (max_rows, len(rows), esc(tbl.name))
        rows = rows[:max_rows]
    return Raw(html_table(tbl.columns, rows, row_classes) + note)


def json_html(obj):
    """Any JSON value as nested HTML tables (meta.json, suggested.json, peers)."""
    if isinstance(obj, dict):
        return html_table(["key", "value"], [[k, json_html(v)] for k, v in obj.items()], cls="kv")
    if isinstance(obj, list):
        if all(isinstance(v, dict) for v in obj) and obj:
            keys = list(OrderedDict((k, 0) for v in obj for k in v))
            return html_table(keys, [[json_html(v.get(k, "")) for k in keys] for v in obj])
        if all(not isinstance(v, (dict, list)) for v in obj):
            return Raw(esc(", ".join(v if isinstance(v, str) else fmt(v, 6) for v in obj)))
        return Raw("<br>".join(json_html(v) for v in obj))
    return Raw(esc(obj if isinstance(obj, str) else fmt(obj, 8)))


def details(summary, inner):
    return Raw("<details><summary>%s</summary>%s</details>" % (esc(summary), esc(inner)))


def para(text, cls=None):
    return tag("p", text, cls)


def confidence(p):
    """1 - p as a percentage, but never "100 %": below 1e-16 a double cannot tell 1 - p
    from 1, so SPEC 5 has it printed as "p < 1e-16"."""
    p = to_float(p)
    if math.isnan(p):
        return "–"
    if p < 1e-16:
        return "p < 1e-16"
    # Two decimals (99.99 %), not significant digits: at three, 99.99 % would read 100 %.
    text = "%.2f %%" % (100 * (1 - p))
    return text if text != "100.00 %" else "p = %s" % fmt(p, 2)
