"""Section "Where multirate pays" (SPEC 4.8, study `crossover`): on quadrotor-rotors, the
speed-up of the best multirate method over the best single-rate one at equal accuracy
against the scale separation |lambda_fast| / |lambda_slow| of each tau_m, one curve per
accuracy band, with the per-tau_m work-precision panels and a headline generated from
the numbers."""

import math
import os

import numpy as np

from .. import equal, targets
from ..common import natural_key, to_float
from ..markup import Raw, esc, fmt, html_table, para, tag
from ..plotting import marker_cycle, method_style, outside_legend, subplots

STUDY = "crossover"
# The headline's comparison: SPEC 3's global state error and wall time.
HEADLINE_METRIC, HEADLINE_MEASURE = "error", "time_us"


SWEPT = "swept point"
AXIS_LABELS = {"time_us": "wall time per run [µs]", "rhs_evals": "RHS component evaluations",
               "error": "global state error [-]", "e_pos": "e_pos, max position rel. error [-]"}


def judge(d):
    """The band's verdict by SPEC 3's rule (equal.verdict), whatever the study wrote: a side
    whose cost is a swept point (older results: its coarsest run, more accurate than the
    band) is not a cost at equal accuracy, so that band has no factor and no winner; a
    factor with an interval wins only when the whole interval lies beyond 1.1, one without
    beyond 1.2 (its `interval` is then False)."""
    f, lo, hi = d["factor"], d.get("factor_ci95_low", math.nan), d.get("factor_ci95_high", math.nan)
    d["interval"] = math.isfinite(lo) and math.isfinite(hi)
    swept = [k for k in ("best_single_basis", "best_multirate_basis") if d.get(k) == SWEPT]
    if swept:
        d.update(factor=math.nan, factor_ci95_low=math.nan, factor_ci95_high=math.nan,
                 verdict="not at equal accuracy", swept=True)
        for k in swept:  # a swept point's cost is a bound, not the cost at the band: not printed
            d[k.replace("_basis", "_cost")] = "swept point"
        return d
    study = d["verdict"]
    d["verdict"] = equal_accuracy_verdict(d, d.get("equal_accuracy_verdict") or study)
    d["equal_accuracy_verdict"] = d["verdict"]
    return judge_dominance(d, study)


def equal_accuracy_verdict(d, written):
    """The verdict between the lines that reach the band (SPEC 3's rule on the factor)."""
    f, lo, hi = d["factor"], d.get("factor_ci95_low", math.nan), d.get("factor_ci95_high", math.nan)
    if written in ("unreached", equal.NOT_REACHED):
        return equal.NOT_REACHED
    if not (math.isfinite(f) and f > 0):
        return written  # one kind alone reaches the band: the study's verdict names it
    if f >= 1:
        v = equal.verdict(f, lo if d["interval"] else None)
        return "multirate" if v == "winner" else "tie"
    v = equal.verdict(1 / f, 1 / hi if d["interval"] else None)
    return "single-rate" if v == "winner" else "tie"


def judge_dominance(d, study):
    """The band's winner when it reaches the band at a run more accurate than the band (SPEC
    3: the cost to reach error <= E is that run's own cost when no cheaper way to E exists;
    the study's `dominates` columns, re-checked here): more accurate and cheaper than the
    other kind's cost at the band, so it dominates.  It is a win with its factor like any
    other (the verdict stays the one at equal accuracy); `dominant_kind` names its kind."""
    d["dominant_kind"] = ""
    kind = d.get("dominates", "")
    if kind not in ("multirate", "single-rate") or not d.get("dominant") or d["verdict"] != kind:
        return d
    if not (to_float(d.get("dominant_error")) < to_float(d.get("error_target"))):
        return d
    d["dominant_kind"] = kind
    return d


def dominates(r, kind=None):
    """True when a line of `kind` (any with None) dominates the band (judge_dominance)."""
    k = r.get("dominant_kind", "")
    return bool(k) and (kind is None or k == kind)


def dominant_text(r):
    """'mri-adaptive/dirk on rotors reaches the band at a run more accurate than it (rtol = 0.1: e_pos 0.00027
    at 179 µs [170, 190]), 2.03× [1.5, 2.5] cheaper than the best single-rate cvode/BDF's cost to reach it'."""
    kind = r.get("dominant_kind", "")
    other = r.get("best_single", "") if kind == "multirate" else who(r.get("best_multirate", ""),
                                                                        r.get("best_multirate_partition"))
    lo, hi = to_float(r.get("dominance_factor_ci95_low")), to_float(r.get("dominance_factor_ci95_high"))
    clo, chi = to_float(r.get("dominant_cost_ci95_low")), to_float(r.get("dominant_cost_ci95_high"))
    cost = "%s µs" % fmt(to_float(r.get("dominant_cost")), 3)
    if math.isfinite(clo) and math.isfinite(chi) and clo != chi:
        cost += " [%s, %s]" % (fmt(clo, 3), fmt(chi, 3))
    name = r.get("dominant_parameter_name") or "parameter"
    return ("%s reaches the band at a run more accurate than it (%s = %s: %s %s at %s), %s cheaper than the best "
            "%s %s's cost to reach it" % (
                who(r.get("dominant", ""), r.get("dominant_partition")), name, fmt(to_float(r.get("dominant_parameter")), 3),
                r.get("metric", "error"), fmt(to_float(r.get("dominant_error")), 3), cost,
                equal.factor_text(to_float(r.get("dominance_factor")), lo if math.isfinite(lo) else None,
                                  hi if math.isfinite(hi) else None),
                "single-rate" if kind == "multirate" else "multirate", other))


def band_rows(tbl, metric, measure):
    """bands.csv rows of one metric and cost measure as dicts with numbers parsed, judged."""
    out = []
    for r in tbl.rows():
        if r["metric"] != metric or r["cost_measure"] != measure:
            continue
        d = dict(r)
        for k in ("tau_m", "separation", "error_target", "factor", "tie_band", "factor_ci95_low", "factor_ci95_high",
                  "dominant_parameter", "dominant_error", "dominant_cost", "dominant_cost_ci95_low",
                  "dominant_cost_ci95_high", "dominance_factor", "dominance_factor_ci95_low",
                  "dominance_factor_ci95_high"):
            d[k] = to_float(r.get(k))
        out.append(judge(d))
    return out


def headline(rows):
    """One sentence from the bands of one metric and measure: from which separation on
    and at which accuracies multirate wins and by how much, or that it does not; then the
    bands where multirate wins at a run already more accurate than the band (it dominates)."""
    if not rows:
        return "The crossover study has no bands to judge."
    return headline_at_equal_accuracy(rows) + dominance_sentence(rows)


def dominance_sentence(rows):
    """' Won at a run more accurate than the band: at tau_m = 0.5 ms, error 0.01, mri-adaptive/dirk ...' or ''."""
    dom = [r for r in rows if dominates(r, "multirate")]
    if not dom:
        return ""
    dom.sort(key=lambda r: (-r["tau_m"], -r["error_target"]))
    return (" Won at a run already more accurate than the band (counted above): %s." % "; ".join(
        "at tau_m = %s s (separation %s), error %s, %s" % (fmt(r["tau_m"], 3), fmt(r["separation"], 3),
                                                           fmt(r["error_target"], 1), dominant_text(r))
        for r in dom))


def headline_at_equal_accuracy(rows):
    taus = sorted({r["tau_m"] for r in rows}, reverse=True)  # least separated first
    sep = {r["tau_m"]: r["separation"] for r in rows}
    wins = []
    for target in sorted({r["error_target"] for r in rows}, reverse=True):
        by_tau = {r["tau_m"]: r for r in rows if r["error_target"] == target}
        won = [t for t in taus if t in by_tau and by_tau[t]["verdict"] == "multirate"
               and math.isfinite(by_tau[t]["factor"])]
        if won:
            first = won[0]
            best = max(by_tau[t]["factor"] for t in won)
            # "From a separation on" only when it keeps winning at every larger separation.
            holds = won == [t for t in taus if t <= first and t in by_tau]
            wins.append((target, first, by_tau[first]["factor"], best, holds, won))
    if not wins:
        compared = [r for r in rows if math.isfinite(r["factor"])]
        if not compared:
            return ("No accuracy band is reached by both a multirate and a single-rate method, so "
                    "there is no comparison at equal accuracy.")
        best = max(compared, key=lambda r: r["factor"])
        # Where it should pay most: the most separated tau_m, its closest band.
        most = max(compared, key=lambda r: (r["separation"], r["factor"]))
        # At the largest separation: who is cheaper by the medians (the verdict there is a tie or a loss).
        there = ("the best single-rate method (%s) is still %s× cheaper" % (most.get("best_single", "?"),
                                                                           fmt(1 / most["factor"], 3))
                 if most["factor"] < 1 else
                 "the best multirate method is %s× cheaper than the best single-rate one (%s) by the medians, a tie "
                 "by the rule" % (fmt(most["factor"], 3), most.get("best_single", "?")))
        return ("Multirate does not pay here: at no tau_m (separations %s to %s) does a multirate method "
                "beat the best single-rate one by more than a tie at equal accuracy; its best factor is "
                "%s× (error %s, tau_m = %s s), and at the largest separation, %s (tau_m = %s s), %s at error %s."
                % (fmt(min(sep.values()), 3), fmt(max(sep.values()), 3), fmt(best["factor"], 3),
                   fmt(best["error_target"], 1), fmt(best["tau_m"], 3), fmt(most["separation"], 3),
                   fmt(most["tau_m"], 3), there, fmt(most["error_target"], 1)))
    parts = []
    for t, first, f, b, holds, won in wins:
        if holds:
            parts.append("at error %s from separation %s (tau_m = %s s) on, by %s× there and up to %s×"
                         % (fmt(t, 1), fmt(sep[first], 3), fmt(first, 3), fmt(f, 3), fmt(b, 3)))
        else:
            parts.append("at error %s only at separation %s (tau_m = %s s), by up to %s×, not at every "
                         "larger separation" % (fmt(t, 1), ", ".join(fmt(sep[w], 3) for w in won),
                                                ", ".join(fmt(w, 3) for w in won), fmt(b, 3)))
    lead = ("Multirate pays: it beats" if any(w[4] for w in wins) else
            "Multirate wins only in isolated cases, not from a separation on: it beats")
    return lead + " the best single-rate method by more than a tie " + "; ".join(parts) + \
        ". Elsewhere it ties or loses."


# Issue 21's targets, measured in e_pos and wall time at equal accuracy (SPEC 3): (tau_m [s],
# e_pos band, the factor best single-rate cost / best multirate cost the target asks for;
# 1 = "the best multirate method costs no more than the best single-rate one").
TARGET_METRIC, TARGET_MEASURE = "e_pos", "time_us"
TARGETS = ((0.0005, 1e-2, 1.0), (0.0005, 1e-3, 1.0), (0.0005, 1e-5, 1.0), (0.005, 1e-3, 1.5))
# SPEC 4.8's published simulators' motor constants.
VEHICLES = (("RotorPy's Crazyflie", 0.072), ("PX4 SIH", 0.05), ("Flightmare", 1e-4))
# Single-rate methods that treat the rotor lag implicitly with adaptive steps.
IMPLICIT_ADAPTIVE = ("cvode", "arkode-imex")
# Fixed-step explicit single-rate methods and their real-axis stability bound h < c tau_m on
# the rotor lag (c = 2 for Euler, 2.79 for RK4, as in the failure table).
EXPLICIT_BOUND = {"euler": 2.0, "rk4": 2.7853}
MET, TIE, MISSED, UNMEASURED = "met", "undecided (a tie)", "missed", "not measured"


def same_tau(a, b):
    return math.isfinite(a) and math.isfinite(b) and math.isclose(a, b, rel_tol=1e-6)


def who(method, partition):
    return method if partition in ("", "none", None) else "%s on %s" % (method, partition)


def ms(tau):
    return "%s ms" % fmt(1e3 * tau, 3)


def judged_factor(r):
    """The factor single / multirate with its interval as text ('0.43× [0.4, 0.5]'), its
    coverage where bands.csv has it (factor_ci_level) and "near the threshold" where the
    deciding bound lies within 5 % of it (near_threshold, issue 32)."""
    text = equal.factor_text(r["factor"], r.get("factor_ci95_low") if r.get("interval") else None,
                             r.get("factor_ci95_high") if r.get("interval") else None)
    return text + interval_notes(r)


def interval_notes(r):
    """' (coverage 96.9 %, near the threshold)' from a bands row's appended columns."""
    notes = []
    level = to_float(r.get("factor_ci_level"))
    if r.get("interval") and math.isfinite(level):
        notes.append("coverage %s %%" % fmt(100 * level, 3))
    if to_float(r.get("near_threshold")) == 1:
        notes.append("near the threshold")
    return " (%s)" % ", ".join(notes) if notes else ""


def inverse_factor(r):
    """multirate / single-rate (how much cheaper single-rate is) with the interval inverted."""
    f, lo, hi = r["factor"], r.get("factor_ci95_low"), r.get("factor_ci95_high")
    if r.get("interval") and lo and hi:
        return equal.factor_text(1 / f, 1 / hi, 1 / lo)
    return equal.factor_text(1 / f)


class Evidence:
    """points.csv and failures.csv of the crossover, for the reasons behind a verdict."""

    def __init__(self, points=None, failures=None):
        self.points = [dict(r) for r in points.rows()] if points is not None else []
        self.failures = [dict(r) for r in failures.rows()] if failures is not None else []

    def runs(self, tau, method, partition):
        return [r for r in self.points if same_tau(to_float(r.get("tau_m")), tau) and r.get("method") == method
                and r.get("partition", "none") == partition and r.get("status") == "ok"]

    def nearest(self, tau, method, partition, parameter):
        """The ok run of a line nearest (in log) to the interpolated parameter: its steps and time."""
        runs = [r for r in self.runs(tau, method, partition) if to_float(r.get("parameter")) > 0]
        if not runs or not (to_float(parameter) > 0):
            return None
        r = min(runs, key=lambda r: abs(math.log(to_float(r["parameter"]) / to_float(parameter))))
        t = to_float(r.get("time_us_median", r.get("time_us")))
        slow = to_float(r.get("steps_slow"))
        return dict(parameter=to_float(r["parameter"]), name=r.get("parameter_name", ""), time=t, slow=slow,
                    fast=to_float(r.get("steps_fast")), per_step=t / slow if slow > 0 else math.nan)

    def substep_failures(self, tau):
        """(failed multirate points past an explicit fast-substep bound, multirate points, bounds)."""
        fails = [f for f in self.failures if same_tau(to_float(f.get("tau_m")), tau)
                 and f.get("bound", "").startswith("explicit fast substep")]
        mr = [r for r in self.points if same_tau(to_float(r.get("tau_m")), tau) and to_float(r.get("multirate")) == 1]
        return len(fails), len(mr), sorted({f["bound"] for f in fails})

    def exponential_step_cost(self, tau):
        """{partition: median cost of one macro step} of the exponential mr-euler lines."""
        by = {}
        for r in self.points:
            if not (same_tau(to_float(r.get("tau_m")), tau) and "exponential" in r.get("method", "")
                    and r.get("status") == "ok" and to_float(r.get("steps_slow")) > 0):
                continue
            c = to_float(r.get("time_us_median", r.get("time_us"))) / to_float(r.get("steps_slow"))
            if math.isfinite(c):
                by.setdefault(r.get("partition", "none"), []).append(c)
        return {p: float(np.median(c)) for p, c in sorted(by.items())}

    def fast_steps(self, tau, method, partition):
        """[(parameter, slow steps, fast steps)] of a line's ok runs, loosest first."""
        runs = [(to_float(r.get("parameter")), to_float(r.get("steps_slow")), to_float(r.get("steps_fast")))
                for r in self.runs(tau, method, partition)]
        return sorted((x for x in runs if all(math.isfinite(v) and v > 0 for v in x)), key=lambda x: -x[0])


def reasons(r, ev):
    """Why the best single-rate method wins or ties at this band, from the data: its steps
    and cost per step against the best multirate line's, the explicit-substep bound the
    multirate lines failed at, the exponential step's cost per macro step."""
    out, tau = [], r["tau_m"]
    single, mr = r.get("best_single", ""), r.get("best_multirate", "")
    s = ev.nearest(tau, single, r.get("best_single_partition", "none"), r.get("best_single_parameter")) if single else None
    m = ev.nearest(tau, mr, r.get("best_multirate_partition", "none"), r.get("best_multirate_parameter")) if mr else None
    base = single.split("/")[0]
    # by the medians (or multirate does not reach the band)
    cheaper_single = not (r["factor"] >= 1)
    if base in IMPLICIT_ADAPTIVE and cheaper_single:
        out.append("the best single-rate line is an adaptive implicit method (%s)" % single)
    h = to_float(r.get("best_single_parameter"))
    if base in EXPLICIT_BOUND and cheaper_single and 0 < h / tau <= EXPLICIT_BOUND[base]:
        out.append("the explicit single-rate step (%s, h ≈ %s s, h / tau_m = %s) is inside its stability bound on the "
                   "rotor lag (%s tau_m): the lag does not force a small step" % (
                       single, fmt(h, 3), fmt(h / tau, 3), fmt(EXPLICIT_BOUND[base], 3)))
    if s and m and s["slow"] > 0 and m["slow"] > 0:
        t = ("at the runs nearest the band, %s takes %s steps at %s µs each (%s = %s) and %s takes %s slow steps"
             % (single, fmt(s["slow"]), fmt(s["per_step"], 3), s["name"], fmt(s["parameter"], 3),
                who(mr, r.get("best_multirate_partition")), fmt(m["slow"])))
        if math.isfinite(m["fast"]) and m["fast"] != m["slow"]:
            t += " (%s fast)" % fmt(m["fast"])
        t += " at %s µs per slow step (%s = %s)" % (fmt(m["per_step"], 3), m["name"], fmt(m["parameter"], 3))
        out.append(t)
    failed, total, bounds = ev.substep_failures(tau)
    if failed:
        out.append("%d of the %d multirate points at this tau_m failed past the stability bound of an explicit "
                   "fast substep (%s)" % (failed, total, "; ".join(bounds)))
    if m and r.get("best_multirate_partition") and m["name"] == "rtol":
        out += inner_steps(ev.fast_steps(tau, mr, r["best_multirate_partition"]), who(mr, r["best_multirate_partition"]))
    c = ev.exponential_step_cost(tau)
    if c and s and math.isfinite(s["per_step"]):
        out.append("an exponential macro step (phi1 of the fast block, first order) costs %s against %s µs per "
                   "step of %s" % (", ".join("%s µs on %s" % (fmt(v, 3), p) for p, v in c.items()),
                                   fmt(s["per_step"], 3), single))
    return out


def inner_steps(runs, name):
    """An adaptive multirate line's fast steps over its tolerance sweep: flat at the loose end
    (within 1.5× over its three loosest tolerances) says the tolerance does not set them there.
    What does is not in the data (a stability bound would be for an explicit inner method;
    /dirk's is implicit), so the page says only what the counts show."""
    if len(runs) < 3:
        return []
    fast = [f for _, _, f in runs]
    slow = [s for _, s, _ in runs]
    t = ("over its sweep (rtol %s to %s) the fast steps of %s go from %s to %s, its slow steps from %s to %s"
         % (fmt(runs[0][0], 3), fmt(runs[-1][0], 3), name, fmt(fast[0]), fmt(fast[-1]), fmt(slow[0]), fmt(slow[-1])))
    loose = fast[:3]
    if max(loose) <= 1.5 * min(loose):
        t += ("; flat at its three loosest tolerances (%s to %s fast steps): there the tolerance does not set "
              "the fast step" % (fmt(min(loose)), fmt(max(loose))))
    return [t]


def target_status(r, lead, swept=False):
    """(status, text) of one target from its judged band row (None: not in the results;
    swept: its tau_m is, the band is not)."""
    if r is None:
        return UNMEASURED, ("not measured: the band is not in these results" if swept else
                            "not measured: this tau_m is not in these results")
    v, f = r["verdict"], r["factor"]
    if v == equal.NOT_REACHED:
        return UNMEASURED, "not measured: no method reaches the band"
    if r.get("swept"):
        return UNMEASURED, "not measured: the band is not at equal accuracy (older results)"
    if not math.isfinite(f):
        if v == "multirate":
            return MET, "met: only a multirate method reaches the band"
        return MISSED, "missed: no multirate method reaches the band"
    if v == "multirate":
        if f >= lead:
            return MET, "met: multirate wins by %s" % judged_factor(r)
        return MISSED, "missed by %s×: multirate wins, but by less than the %s× asked" % (fmt(lead / f, 3), fmt(lead))
    if v == "tie":
        if lead > 1:
            if f < lead:
                return MISSED, "missed by %s× (medians): a tie is no %s× lead" % (fmt(lead / f, 3), fmt(lead))
            # The medians give the lead, the interval does not: undecided, not "missed by < 1×".
            return TIE, ("undecided: the medians lead by %s× (%s× asked), but the interval %s reaches below "
                         "1.1: a tie by SPEC 3's rule" % (fmt(f, 3), fmt(lead), judged_factor(r)))
        by = "the medians favour multirate" if f >= 1 else "by the medians missed by %s×" % fmt(1 / f, 3)
        text = "undecided: a tie by SPEC 3's rule, the interval reaching from below 1.1 to above 1/1.1 (%s)" % by
        lo, hi = r.get("factor_ci95_low"), r.get("factor_ci95_high")
        if r.get("interval") and lo and hi and hi / lo > 10:
            text += "; its ends are %s× apart: the repeated timings were noisy" % fmt(hi / lo, 3)
        return TIE, text
    return MISSED, "missed by %s×: the best single-rate method wins" % fmt(lead / f, 3)


def target_items(rows, ev, rhs_rows=()):
    """Issue 21's targets, each 'target: ..., measured: ..., met / missed by ...' in wall time,
    then the same band in RHS equivalents (rhs_rows): [(status, text)]."""
    items = [(status, text + rhs_counterpart(rhs_rows, text_row)) for status, text, text_row in
             _target_items(rows, ev)]
    return items


def rhs_counterpart(rhs_rows, r):
    """' In RHS equivalents: single-rate: 0.22× (cvode / ...).' for a target's band, or ''."""
    if r is None or not rhs_rows:
        return ""
    return " In RHS equivalents: %s." % rhs_band_cell(matching(rhs_rows, r))


def _target_items(rows, ev):
    items = []
    for tau, band, lead in TARGETS:
        r = next((x for x in rows if same_tau(x["tau_m"], tau) and math.isclose(x["error_target"], band)), None)
        sep = next((x["separation"] for x in rows if same_tau(x["tau_m"], tau)), math.nan)
        head = "tau_m = %s%s, e_pos ≤ %s" % (ms(tau), " (separation %s)" % fmt(sep, 3) if math.isfinite(sep) else "",
                                             fmt(band, 1))
        ask = ("the best multirate method costs no more than the best single-rate one, CVODE and arkode-imex "
               "included" if lead == 1 else "the best multirate method leads the best single-rate one by %s×" % fmt(lead))
        status, verdict = target_status(r, lead, math.isfinite(sep))
        if r is None or status == UNMEASURED and r["verdict"] == equal.NOT_REACHED:
            items.append((status, "%s: target: %s; %s." % (head, ask, verdict), r))
            continue
        got = []
        if r.get("best_multirate"):
            got.append("best multirate %s %s µs" % (who(r["best_multirate"], r.get("best_multirate_partition")),
                                                     fmt(r.get("best_multirate_cost"), 3)))
        else:
            got.append("no multirate method reaches it")
        if r.get("best_single"):
            got.append("best single-rate %s %s µs" % (r["best_single"], fmt(r.get("best_single_cost"), 3)))
        if math.isfinite(r["factor"]):
            ea = r.get("equal_accuracy_verdict", r["verdict"])
            got.append("factor single / multirate %s, SPEC 3's verdict: %s" % (
                judged_factor(r), {"multirate": "win", "single-rate": "loss"}.get(ea, ea)))
        text = "%s: target: %s; measured: %s; %s." % (head, ask, ", ".join(got), verdict)
        if status != MET:
            why = reasons(r, ev)
            if why:
                text += " Why: " + "; ".join(why) + "."
        items.append((status, text, r))
    return items


def vehicle_items(rows):
    """'For a vehicle like ..., use ...' per accuracy band (e_pos, wall time), from the bands;
    consecutive bands with the same answer as one, with the first and last factor."""
    taus = sorted({r["tau_m"] for r in rows}, reverse=True)
    out = []
    for name, tau in VEHICLES:
        mine = sorted((r for r in rows if same_tau(r["tau_m"], tau) and r["verdict"] != equal.NOT_REACHED
                       and not r.get("swept")), key=lambda r: -r["error_target"])
        head = "For a vehicle like %s (tau_m = %s s" % (name, fmt(tau, 3))
        if not mine:
            out.append("%s): not in these results (tau_m swept: %s s)." % (
                head, ", ".join(fmt(t, 3) for t in taus) or "none"))
            continue
        groups = []
        for r in mine:
            key, words, factor = use_text(r)
            if groups and groups[-1][0] == key:
                groups[-1][1].append(r)
                groups[-1][3].append(factor)
            else:
                groups.append((key, [r], words, [factor]))
        parts = []
        for _, rs, words, factors in groups:
            a, b = rs[0]["error_target"], rs[-1]["error_target"]
            band = "e_pos ≤ %s" % fmt(a, 1) if a == b else "e_pos from %s to %s" % (fmt(a, 1), fmt(b, 1))
            fs = [f for f in factors if f]
            ftext = "" if not fs else ": %s" % (fs[0] if len(fs) == 1 else "%s … %s" % (fs[0], fs[-1]))
            parts.append("at %s %s%s)" % (band, words, ftext))
        out.append("%s, separation %s): %s." % (head, fmt(mine[0]["separation"], 3), "; ".join(parts)))
    return out


def use_text(r):
    """(grouping key, 'use X (wins over Y', its factor text) for one judged band."""
    mr = who(r.get("best_multirate", ""), r.get("best_multirate_partition")) if r.get("best_multirate") else ""
    single = r.get("best_single", "")
    v = r["verdict"]
    if not math.isfinite(r["factor"]):
        alone = mr if v == "multirate" else single
        return (v, alone), "use %s (the only kind reaching it" % alone, ""
    if v == "multirate":
        return (v, mr, single), "use %s (wins over %s, single / multirate" % (mr, single), judged_factor(r)
    if v == "single-rate":
        return (v, single, mr), "use %s (wins over %s, multirate / single" % (single, mr), inverse_factor(r)
    first, second = (mr, single) if r["factor"] >= 1 else (single, mr)
    return (v, first, second), "use %s or %s (a tie, single / multirate" % (first, second), judged_factor(r)


def part_targets(rep, sec, bands):
    """Issue 21's targets against the measurement, and the advice per published vehicle."""
    rows = band_rows(bands, TARGET_METRIC, TARGET_MEASURE)
    rhs_rows = band_rows(bands, TARGET_METRIC, RHS_MEASURE)
    ev = Evidence(rep.results.optional(rep.results.table, STUDY, "points.csv"),
                  rep.results.optional(rep.results.table, STUDY, "failures.csv"))
    sec.add(tag("h3", "Our targets (e_pos, at equal accuracy; wall time, RHS equivalents beside)"))
    meta = rep.results.meta(STUDY)
    if meta.get("quick"):
        sec.add(para("These results are from a quick run (--quick: shorter sweeps, fewer methods, 3 repetitions, "
                     "tau_m %s s): the targets are measured by the full run (`quadmr study crossover`)." % ", ".join(
                         fmt(t, 3) for t in sorted({r["tau_m"] for r in rows}, reverse=True)), "note"))
    items = target_items(rows, ev, rhs_rows)
    rep.facts["crossover_targets"] = items
    sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(t) for _, t in items)))
    counts = {k: sum(1 for s, _ in items if s == k) for k in (MET, TIE, MISSED, UNMEASURED)}
    sec.add(para("Of %d targets (e_pos, wall time; each item gives the band in RHS equivalents too): %s." % (
        len(items), ", ".join("%d %s" % (n, k) for k, n in counts.items() if n)), "finding"))
    vehicles = [t if "not in these results" in u else t + " In RHS equivalents: " + u.split("): ", 1)[-1]
                for t, u in zip(vehicle_items(rows), vehicle_items(rhs_rows))]
    rep.facts["crossover_vehicles"] = vehicles
    sec.add(tag("h3", "Which integrator for a published vehicle"), para(
        "In e_pos (the target's metric), in wall time, then in RHS equivalents (component evaluations, exact counts: "
        "a winner beyond 1.2); “Use this when” ranks every line, not only the best of each kind, so its answer can "
        "be another method.", "note"), Raw("<ul>%s</ul>" % "".join(
        "<li>%s</li>" % esc(t) for t in vehicles)))


def _yerr(f, lo, hi):
    """Error-bar lengths below and above f from an interval (0, 0 without one)."""
    ok = math.isfinite(lo) and math.isfinite(hi) and lo <= f <= hi
    return (f - lo, hi - f) if ok else (0.0, 0.0)


METRIC_NAMES = {"error": "global state error", "e_pos": "e_pos", "time_us": "wall time", "rhs_evals": "RHS evaluations"}


def speedup_figure(rep, rows, metric, measure):
    """Factor (best single-rate cost / best multirate cost) against separation, a curve per
    band, with its interval as error bars; the bands multirate dominates as open triangles."""
    fig, ax = subplots(w=6.0, h=4.0)
    ax = ax[0][0]
    targets = sorted({r["error_target"] for r in rows}, reverse=True)
    drawn = bars = 0
    for i, target in enumerate(targets):
        pts = sorted((r["separation"], r["factor"]) + _yerr(r["factor"], to_float(r.get("factor_ci95_low")),
                                                             to_float(r.get("factor_ci95_high")))
                     for r in rows if r["error_target"] == target and math.isfinite(r["factor"]) and r["separation"] > 0)
        if not pts:
            continue
        x, y, lo, hi = zip(*pts)
        bars += sum(1 for a, b in zip(lo, hi) if a or b)
        ax.errorbar(x, y, yerr=[lo, hi], capsize=3, label="%s ≤ %s" % (METRIC_NAMES.get(metric, metric), fmt(target, 1)),
                    **marker_cycle(i))
        drawn += 1
    # Bands multirate wins at a run already more accurate than the band (it dominates).
    dom = [(r["separation"], to_float(r.get("dominance_factor"))) + _yerr(
        to_float(r.get("dominance_factor")), to_float(r.get("dominance_factor_ci95_low")),
        to_float(r.get("dominance_factor_ci95_high"))) for r in rows if dominates(r, "multirate") and r["separation"] > 0]
    dom = [d for d in dom if math.isfinite(d[1])]
    if dom:
        x, y, lo, hi = zip(*dom)
        ax.errorbar(x, y, yerr=[lo, hi], ls="none", marker="^", mfc="none", mec="k", ecolor="k", ms=8, capsize=3,
                    label="multirate wins at a run more accurate than the band")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(1 / 1.1, 1.1, color="#bbbbbb", alpha=0.3, label="tie: a win needs the whole interval beyond 1.1")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("scale separation |λ_fast| / |λ_slow|")
    ax.set_ylabel("best single-rate / best multirate %s\nat equal %s" % (
        METRIC_NAMES.get(measure, measure), METRIC_NAMES.get(metric, metric)))
    ax.grid(alpha=0.3, which="both")
    outside_legend(ax)
    level = next((to_float(r.get("factor_ci_level")) for r in rows if math.isfinite(to_float(r.get("factor_ci_level")))),
                 math.nan)
    caption = ("Speed-up of the best multirate method over the best single-rate one at equal accuracy in the %s "
               "(cost: %s), one curve per accuracy band, circles at each tau_m's separation: above the grey band "
               "multirate wins, below it single-rate wins. " % (METRIC_NAMES.get(metric, metric),
                                                                 METRIC_NAMES.get(measure, measure)))
    caption += ("Error bars: the factor's %s (%d of the points have one; a point without is a factor "
                "without repeated timings). " % ("%s %% interval" % fmt(100 * level, 3) if math.isfinite(level) else
                                               "interval as the study wrote it (factor_ci95_low, factor_ci95_high)",
                                               bars) if bars else
                "No factor has an interval (results without repeated timings): no error bars. ")
    caption += "Bands that only one kind reaches are not drawn."
    if dom:
        caption += (" Open triangles: the %d band%s multirate wins at a run already more accurate than the band "
                    "(its cost to reach error ≤ the band, SPEC 3), with that factor's interval." % (
                        len(dom), "" if len(dom) == 1 else "s"))
    return rep.figure(fig, "crossover_speedup_%s_%s" % (metric, measure), caption), drawn


def panels_figure(rep, points, metric, measure):
    """Work-precision per tau_m: every method's curve (failed points left out)."""
    taus = sorted({to_float(v) for v in points.text("tau_m")}, reverse=True)
    ncols = min(3, len(taus))
    nrows = int(math.ceil(len(taus) / float(ncols)))
    fig, axs = subplots(nrows, ncols, w=4.4, h=3.4)
    tau, err, cost = points.num("tau_m"), points.num(metric), points.num(measure)
    ok = np.array([s == "ok" for s in points.text("status")]) & np.isfinite(err) & (err > 0) & np.isfinite(cost)
    multirate = points.num("multirate") if points.has("multirate") else np.zeros(len(points))
    labels = ["%s %s" % (m, p) if p != "none" else m
              for m, p in zip(points.text("method"), points.text("partition"))]
    keys = sorted(set(labels), key=natural_key)
    for k, t in enumerate(taus):
        ax = axs[k // ncols][k % ncols]
        for i, key in enumerate(keys):
            idx = [j for j in range(len(points)) if labels[j] == key and tau[j] == t and ok[j]]
            if not idx:
                continue
            idx.sort(key=lambda j: cost[j])
            style = method_style(key)
            ax.plot(cost[idx], err[idx], ls="-" if multirate[idx[0]] else "--", ms=4,
                    label=key if k == 0 else None, **style)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title("tau_m = %s s" % fmt(t, 3), fontsize="medium")
        ax.set_xlabel(AXIS_LABELS.get(measure, measure))
        ax.set_ylabel(AXIS_LABELS.get(metric, metric))
        ax.grid(alpha=0.3, which="both")
    for k in range(len(taus), nrows * ncols):
        axs[k // ncols][k % ncols].axis("off")
    # Below the panels (saved with bbox_inches="tight", so it is kept in the image).
    fig.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=3, fontsize="small", frameon=False)
    return rep.figure(fig, "crossover_panels_%s_%s" % (metric, measure),
                      "Work-precision per tau_m (%s against %s; solid: multirate, dashed: single-rate), "
                      "errors against CVODE at 1e-12 on the same tau_m." % (metric, measure))


def part_crossover(rep, sec):
    bands = rep.results.table(STUDY, "bands.csv").require(
        STUDY, "tau_m", "separation", "metric", "cost_measure", "error_target", "verdict", "factor")
    rows = band_rows(bands, HEADLINE_METRIC, HEADLINE_MEASURE)
    rhs_rows = band_rows(bands, HEADLINE_METRIC, RHS_MEASURE)
    # One metric per verdict, named, in wall time and in RHS equivalents side by side (issue
    # 32): the headline is in the global state error, the paragraph after it in e_pos.
    sentence = both_measures_sentence("the global state error", rows, rhs_rows)
    rep.facts["crossover"] = sentence
    sec.add(para(sentence, "finding"))
    part_targets(rep, sec, bands)
    fig, _ = speedup_figure(rep, rows, HEADLINE_METRIC, HEADLINE_MEASURE)
    sec.add(fig)
    sec.add(para(both_measures_sentence("e_pos", band_rows(bands, "e_pos", HEADLINE_MEASURE),
                                        band_rows(bands, "e_pos", RHS_MEASURE))))
    points = rep.results.optional(rep.results.table, STUDY, "points.csv")
    if points is not None and points.has("tau_m", "method", "partition", "status", "error", "time_us"):
        sec.add(panels_figure(rep, points, HEADLINE_METRIC, HEADLINE_MEASURE))
    table = [[fmt(r["tau_m"], 3), fmt(r["separation"], 3), fmt(r["error_target"], 1), r["verdict"],
              "%s %s" % (r.get("best_single", ""), fmt(r.get("best_single_cost"), 3)),
              "%s %s %s" % (r.get("best_multirate", ""), r.get("best_multirate_partition", ""),
                            fmt(r.get("best_multirate_cost"), 3)),
              judged_factor(r),
              dominant_text(r) if dominates(r) else "",
              rhs_band_cell(matching(rhs_rows, r)),
              survival_cell(r, matching(rhs_rows, r))]
             for r in rows if r["verdict"] != equal.NOT_REACHED]
    sec.add(html_table(["tau_m [s]", "separation", "global error band", "wall time: verdict",
                        "best single-rate (µs)", "best multirate (µs)",
                        "wall time: factor single / multirate [interval] (coverage)",
                        "won at a run more accurate than the band",
                        "RHS equivalents: verdict, factor single / multirate",
                        "multirate's win survives against the same-code baseline (esdirk / erk-adaptive)?"], table))
    ndom = sum(1 for r in rows if dominates(r))
    if ndom:
        sec.add(para("In %d of %d bands the winner reaches the band at a run already more accurate than it (the last "
                     "column names the run): by SPEC 3 that run's cost is its cost to reach error <= the "
                     "band, so it wins with its factor, more accurate and cheaper at once." % (ndom, len(rows)), "note"))
    swept = sum(1 for r in rows if r.get("swept"))
    if swept:
        sec.add(para("%d of %d bands are “not at equal accuracy”: the study priced one side at a swept point more "
                     "accurate than the band (results from an older version of the study), so they have "
                     "no factor and no winner; “Use this when” recomputes every band from points.csv." % (
                         swept, len(rows)), "note"))
    part_same_code(rep, sec, bands)
    part_failures(rep, sec)
    sec.add(para(Raw("Raw data: %s, %s, %s." % (rep.raw_link(STUDY, "bands.csv"), rep.raw_link(STUDY, "points.csv"),
                                                rep.raw_link(STUDY, "summary.json"))), "note"))


RHS_MEASURE = "rhs_evals"  # bands.csv's count measure: component evaluations (RHS equivalents x 16)


def both_measures_sentence(metric_words, time_rows, rhs_rows):
    """'In the global state error, in wall time: <headline>  In RHS equivalents: <headline>'."""
    return "In %s, in wall time: %s In RHS equivalents (component evaluations, exact counts): %s" % (
        metric_words, headline(time_rows), headline(rhs_rows))


def matching(rows, r):
    """The row of `rows` at r's tau_m and band (the same band in the other cost measure), or None."""
    return next((x for x in rows if same_tau(x["tau_m"], r["tau_m"])
                 and math.isclose(x["error_target"], r["error_target"])), None)


def rhs_band_cell(r):
    """A band's verdict in RHS equivalents: 'single-rate: 0.22× (cvode / mri-adaptive/dirk)'."""
    if r is None:
        return "–"
    if r["verdict"] == equal.NOT_REACHED:
        return equal.NOT_REACHED
    if not math.isfinite(r["factor"]):
        return "%s (the only kind reaching it)" % r["verdict"]
    return "%s: %s× (%s / %s)" % (r["verdict"], fmt(r["factor"], 3), r.get("best_single", ""),
                                  who(r.get("best_multirate", ""), r.get("best_multirate_partition")))


def survival_word(r):
    """Whether a band's multirate win survives against the same-code baseline: 'yes', 'tie',
    'no', 'baseline not reached', 'no multirate win' or '–' (results without the columns)."""
    if r is None or not r.get("verdict_over_same_code") and not r.get("same_code_baseline"):
        return "–"
    if r["verdict"] != "multirate":
        return "no multirate win"
    if not r.get("same_code_baseline"):
        return "baseline not reached"
    return {"multirate": "yes", "tie": "tie", "baseline": "no"}.get(baseline_verdict(r, "same_code"), "–")


def survival_cell(r, rhs):
    """'wall time: yes (esdirk 2.1×); RHS equivalents: no multirate win'."""
    parts = []
    for what, x in (("wall time", r), ("RHS equivalents", rhs)):
        w = survival_word(x)
        f = to_float(x.get("factor_over_same_code")) if x else math.nan
        if w in ("yes", "tie", "no") and math.isfinite(f):
            w += " (%s %s×)" % (x.get("same_code_baseline", ""), fmt(f, 3))
        parts.append("%s: %s" % (what, w))
    return "; ".join(parts)


def failure_rows(tbl):
    """failure_groups.csv as dicts, most points first."""
    rows = [dict(r) for r in tbl.rows()]
    for r in rows:
        r["points"] = int(to_float(r.get("points")) or 0)
    return sorted(rows, key=lambda r: -r["points"])


# The best multirate line against the single-rate lines of the same code (esdirk,
# erk-adaptive: mri-adaptive's inner methods alone on the whole state) and against CVODE:
# bands.csv's `*_over_same_code` and `*_over_cvode` columns (absent in older results).
BASELINES = (("same_code", "the same-code baseline (esdirk / erk-adaptive)"), ("cvode", "CVODE"))
MEASURE_WORDS = {"time_us": "wall time", "rhs_evals": "RHS equivalents"}


def has_baselines(bands):
    return bands.has(*["verdict_over_%s" % who for who, _ in BASELINES])


def baseline_verdict(r, who):
    """SPEC 3's verdict of the best multirate line over the `who` baseline, recomputed from the
    factor and its interval (equal.verdict): 'multirate', 'baseline', 'tie' or 'not reached'
    (as the study's: one side alone reaching the band wins it)."""
    f = to_float(r.get("factor_over_%s" % who))
    lo, hi = to_float(r.get("factor_over_%s_ci95_low" % who)), to_float(r.get("factor_over_%s_ci95_high" % who))
    interval = math.isfinite(lo) and math.isfinite(hi) and r.get("cost_measure") == "time_us"
    if not (math.isfinite(f) and f > 0):
        written = r.get("verdict_over_%s" % who, "")
        return "baseline" if written in ("same-code", "cvode") else written or equal.NOT_REACHED
    if f >= 1:
        return "multirate" if equal.verdict(f, lo if interval else None) == "winner" else "tie"
    return "baseline" if equal.verdict(1 / f, 1 / hi if interval else None) == "winner" else "tie"


def baseline_factor_text(r, who):
    """'esdirk: 2.1× [1.8, 2.4]' (multirate's factor over the group's cheapest line), or '–'."""
    f = to_float(r.get("factor_over_%s" % who))
    if not math.isfinite(f):
        return "–" if not r.get("%s_baseline" % who) else "%s: multirate not reached" % r["%s_baseline" % who]
    lo, hi = to_float(r.get("factor_over_%s_ci95_low" % who)), to_float(r.get("factor_over_%s_ci95_high" % who))
    timed = r.get("cost_measure") == "time_us"
    v = baseline_verdict(r, who)
    return "%s: %s%s" % (r.get("%s_baseline" % who, ""),
                         equal.factor_text(f, lo if timed else None, hi if timed else None),
                         "" if v == "multirate" else " (%s)" % ("a tie" if v == "tie" else "%s wins" % r.get("%s_baseline" % who, "")))


def survival_counts(rows, who):
    """Of the bands a multirate line wins over the best single-rate line: how many it wins over
    the `who` baseline too (`survive`), ties with it, loses to it, and where no run of the
    baseline is that accurate (`unreached`)."""
    wins = [r for r in rows if r["verdict"] == "multirate"]
    out = {"wins": len(wins), "survive": 0, "tie": 0, "lost": 0, "unreached": 0}
    for r in wins:
        if not r.get("%s_baseline" % who):
            out["unreached"] += 1
            continue
        v = baseline_verdict(r, who)
        out[{"multirate": "survive", "tie": "tie", "baseline": "lost"}.get(v, "unreached")] += 1
    return out


def same_code_sentence(bands, metric, preamble=True):
    """Does a multirate win survive against the same-code baseline, in wall time and in RHS
    equivalents: '' when the results have no such columns.  preamble=False: 'In e_pos: ...'."""
    if not has_baselines(bands):
        return ""
    parts = []
    for measure in ("time_us", "rhs_evals"):
        c = survival_counts(band_rows(bands, metric, measure), "same_code")
        if not c["wins"]:
            parts.append("in %s multirate wins no band over the best single-rate line" % MEASURE_WORDS[measure])
            continue
        parts.append("in %s multirate wins %d bands over the best single-rate line and of these %d over the "
                     "same-code baseline too%s%s%s" % (
                         MEASURE_WORDS[measure], c["wins"], c["survive"],
                         ", %d a tie with it" % c["tie"] if c["tie"] else "",
                         ", %d lost to it" % c["lost"] if c["lost"] else "",
                         ", %d where no same-code run is that accurate" % c["unreached"] if c["unreached"] else ""))
    if not preamble:
        return "In %s: %s." % (metric, "; ".join(parts))
    return ("Against the same-code baselines (esdirk, erk-adaptive: the inner methods of mri-adaptive alone on the "
            "whole state, so a win over them is the method's, not an implementation's; %s, SPEC 3's rule): %s." % (
                metric, "; ".join(parts)))


def part_same_code(rep, sec, bands):
    """The crossover's answer against the same-code baselines and CVODE, in both measures."""
    if not has_baselines(bands):
        sec.add(para("These results have no comparison with the same-code baselines (bands.csv without "
                     "`verdict_over_same_code`: an older version of the study).", "note"))
        part_target_table(rep, sec)
        return
    sec.add(tag("h3", "Against the same-code baseline and CVODE, in wall time and in RHS equivalents"))
    sentence = same_code_sentence(bands, HEADLINE_METRIC)
    rep.facts["crossover_same_code"] = sentence
    sec.add(para(sentence, "finding"), para(same_code_sentence(bands, targets.METRIC, preamble=False)))
    part_target_table(rep, sec)


def part_target_table(rep, sec):
    """Our targets' table (targets.py): computed from points.csv, written to targets.csv."""
    points = rep.results.optional(rep.results.table, STUDY, "points.csv")
    rows = targets.target_rows(points)
    rep.facts["crossover_target_table"] = rows
    if not rows:
        sec.add(para("No target table: crossover/points.csv is missing or has no e_pos column.", "note"))
        return
    path = os.path.join(rep.results.root, "targets.csv")
    try:
        targets.write_csv(path, rows)
    except OSError as exc:  # a read-only results folder: the page still has the table
        rep.unwritable(path, exc)
    targets.write_csv(os.path.join(rep.out, "data", "targets.csv"), rows)
    quick = " These results are from a quick run (--quick): shorter sweeps, fewer repetitions." \
        if rep.results.meta(STUDY).get("quick") else ""
    sec.add(tag("h3", "Our targets' table: the best multirate line over CVODE and over esdirk"), para(Raw(esc(
        "In e_pos, at tau_m = 0.5 and 5 ms, e_pos bands 1e-2 to 1e-5, in wall time and in RHS equivalents (column %s of points.csv): "
        "the best multirate line (the cheapest multirate line at the band in that measure) and its factor = the "
        "baseline's cost to reach e_pos ≤ the band / the multirate line's (SPEC 3), over CVODE and over esdirk "
        "(the same-code implicit baseline), with its 95 %% interval in wall time (counts are exact: no "
        "interval, a winner beyond 1.2); “not reached” where no run of that side is that accurate. Computed by "
        "the report from " % next((r["cost_column"] for r in rows if r.get("cost_measure") == "rhs"), "none")) +
        rep.raw_link(STUDY, "points.csv") + esc("; every number: ") + '<a href="data/targets.csv"><code>targets.csv'
        '</code></a>.' + esc(quick))), html_table(targets.TABLE_HEADER, targets.table(rows)))


def part_failures(rep, sec):
    """The failed points grouped by reason and by the step bound they crossed (SPEC 4.8),
    with the range of step / bound: a ratio above 1 says the bound explains the failure."""
    groups = rep.results.optional(rep.results.table, STUDY, "failure_groups.csv")
    if groups is None or not groups.has("reason", "bound", "points"):
        return
    rows = failure_rows(groups)
    total = sum(r["points"] for r in rows)
    bound = sum(r["points"] for r in rows if r.get("bound", "none") != "none")
    sec.add(para("%d swept points failed; %d of them crossed a step bound (an explicit step above "
                 "its real-axis stability limit on the rotor lag, c tau_m, or on the fastest slow mode, "
                 "c / |lambda_S|; c = 2 for explicit Euler, 2.51 for RK3, 2.79 for RK4). "
                 "The rest failed without crossing one, for the reason given." % (total, bound)))
    table = [[r["reason"], r["bound"], str(r["points"]), r.get("tau_m_values", ""),
              fmt(to_float(r.get("min_step_over_bound")), 3) + " - " +
              fmt(to_float(r.get("max_step_over_bound")), 3),
              r.get("methods", "")] for r in rows]
    sec.add(html_table(["reason", "bound crossed", "points", "tau_m [s]", "step / bound",
                        "methods"], table))
    sec.add(para(Raw("Every failed point: %s." % rep.raw_link(STUDY, "failures.csv")), "note"))
