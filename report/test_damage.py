#!/usr/bin/python3
"""The report as a pipeline over checked data (issue 26): damaged rows and values are left
out and said, a study whose meta.json does not vouch for its files is shown as such and
kept out of the answers, a failing section is one line, a bad --out is one line naming
--out.  Pages are built with placeholder figures (reportcase.placeholder_figures)."""

import contextlib
import io
import json
import os
import re
import shutil
import time
import unittest

from quadmr_report import page
from quadmr_report.core import Report
from quadmr_report.loading import Results, Table, scrub_json
from reportcase import PageCase
from synthetic import write_json


def section(page_html, sid):
    m = re.search(r'<h2 id="%s">(.*?)</section>' % re.escape(sid), page_html, re.S)
    return m.group(1) if m else ""


def text(fragment):
    return " ".join(re.sub(r"<[^>]+>", " ", fragment).split())


def notes(fragment):
    return [text(n) for n in re.findall(r'<p class="missing">(.*?)</p>', fragment, re.S)]


def replace_in(path, old, new, count=1):
    with open(path, newline="") as f:
        s = f.read()
    assert old in s, (path, old)
    with open(path, "w", newline="") as f:
        f.write(s.replace(old, new, count))


# The findings line each study gives on the synthetic results (checked present in a clean
# build, so that their absence below means something).
FINDING_OF = {
    "table2": "Table 2: the paper chose",
    "speedup": "Fig. 4's multirate run saves",
    "stability": "Largest hmax, case by case",
    "eigen": "The fastest closed-loop mode",
    "scale": "Scale (swarm)",
    "crossover": "Crossover (rotor model)",
    "work-precision": "Which integrator, at which accuracy",
}


class TableCheckTest(unittest.TestCase):
    """Table.parse on small texts: what is damage and what is not."""

    def parse(self, body, name="eigen/eigenvalues.csv", header="t,index,re,im"):
        return Table.parse(header + "\n" + body, name)

    def lines(self, tbl):
        return [ln for ln, _ in tbl.damaged]

    def test_nan_inf_and_words_in_a_finite_column_are_damaged_rows(self):
        tbl = self.parse("0,0,-14,0\n0,1,nan,0\n0,2,inf,0\n0,3,-5.2,2\n0,4,minus five,0\n0,5,,0\n")
        self.assertEqual(self.lines(tbl), [3, 4, 6, 7])
        self.assertEqual(list(tbl.num("re")), [-14, -5.2])
        reasons = dict(tbl.damaged)
        self.assertEqual(reasons[3], "re = 'nan' is not a finite number")
        self.assertEqual(reasons[6], "re = 'minus five' is not a number")
        self.assertEqual(reasons[7], "re is empty")

    def test_a_cut_last_row_and_a_repeated_header_are_detected(self):
        tbl = self.parse("0,0,-14,0\nt,index,re,im\n1,0,-13,0\n1,1,-7")
        self.assertEqual(dict(tbl.damaged), {3: "repeats the header",
                                             5: "has 3 fields, the header 4, and the file ends inside it"})
        self.assertEqual(len(tbl), 2)
        # Cut inside a number: the field count is right, the missing newline gives it away.
        tbl = self.parse("0,0,-14,0\n1,1,-7,3.")
        self.assertEqual(dict(tbl.damaged), {3: "is cut: the file ends inside it (no newline after the last row)"})

    def test_a_failed_row_may_hold_non_finite_values_an_ok_row_may_not(self):
        header = "method,partition,parameter,error,e_pos,time_us,rhs_evals,status"
        tbl = self.parse("rk4,none,0.01,1e-3,1e-4,10,400,ok\nrk4,none,0.5,nan,inf,3,20,failed: blow-up\n"
                         "rk4,none,0.1,1e-2,1e-3,inf,40,ok\n", "work-precision/points.csv", header)
        self.assertEqual(dict(tbl.damaged), {4: "time_us = 'inf' is not a finite number"})

    def test_nan_where_a_writer_puts_it_is_not_damage_but_a_word_is(self):
        header = "tau_m,separation,metric,cost_measure,error_target,verdict,factor"
        body = "".join("0.0%d,%d,error,time_us,0.01,tie,%s\n" % (i, i, "nan" if i % 2 else "1.5") for i in range(1, 9))
        self.assertEqual(self.parse(body, "crossover/bands.csv", header).damaged, [])
        tbl = self.parse(body + "0.05,9,error,time_us,0.01,tie,twice\n", "crossover/bands.csv", header)
        self.assertEqual(dict(tbl.damaged), {10: "factor = 'twice' is not a number"})

    def test_a_byte_order_mark_and_a_doubled_column_name(self):
        self.assertEqual(Table.parse("\ufefft,index,re,im\n0,0,-14,0\n", "eigen/eigenvalues.csv").columns,
                         ["t", "index", "re", "im"])
        with self.assertRaisesRegex(ValueError, "the header names re twice"):
            Table.parse("t,re,re\n0,1,2\n", "eigen/eigenvalues.csv")

    def test_rho_may_be_infinite_not_nan(self):
        header = "strategy,partition,m,H,t,rho"
        tbl = self.parse("forward,paper,2,0.1,0,0.5\nforward,paper,2,1.9,0,inf\nforward,paper,2,2,0,nan\n",
                         "stability/rho.csv", header)
        self.assertEqual(self.lines(tbl), [4])

    def test_json_damage_is_removed_and_listed(self):
        obj = json.loads('{"saving_percent": "eighty", "e_pos_paper": NaN, "multirate": "mr-euler-forward",'
                         '"comparison": {"rmse": {"p": Infinity, "p_text": "p = 0.01", "t": -4}}}')
        found = dict(scrub_json(obj))
        self.assertEqual(found, {"saving_percent": '= "eighty" is not a number',
                                 "e_pos_paper": "nan is not a finite number",
                                 "comparison.rmse.p": "inf is not a finite number"})
        self.assertEqual(obj, {"multirate": "mr-euler-forward", "comparison": {"rmse": {"p_text": "p = 0.01", "t": -4}}})

    def test_google_benchmarks_cv_of_a_zero_counter_is_not_damage(self):
        # With repetitions, Google Benchmark's cv aggregate of a counter that is 0 in every
        # repetition is 0/0 = NaN (the full main job's bench.json); a NaN cv whose mean is
        # not 0, or a NaN in a mean, is damage.
        obj = json.loads(
            '{"benchmarks": ['
            '{"name": "BM_Run/euler_mean", "run_name": "BM_Run/euler", "run_type": "aggregate",'
            ' "aggregate_name": "mean", "real_time": 400.0, "jacobian_evals": 0.0, "rhs_evals": 5.0,'
            ' "linear_solves": NaN},'
            '{"name": "BM_Run/euler_cv", "run_name": "BM_Run/euler", "run_type": "aggregate",'
            ' "aggregate_name": "cv", "real_time": 0.05, "jacobian_evals": NaN, "rhs_evals": NaN,'
            ' "linear_solves": NaN}]}')
        found = dict(scrub_json(obj))
        self.assertEqual(found, {"benchmarks[0].linear_solves": "nan is not a finite number",
                                 "benchmarks[1].rhs_evals": "nan is not a finite number",
                                 "benchmarks[1].linear_solves": "nan is not a finite number"})
        self.assertIsNone(obj["benchmarks"][1]["jacobian_evals"])


class StatusTest(PageCase):
    """Results.status: every way meta.json may fail to vouch for a study's files."""

    def status(self, study):
        self.touch_meta()
        return Results(self.results).status(study)

    def test_each_kind_of_meta_json(self):
        self.assertEqual(self.status("eigen"), "")
        meta = os.path.join(self.results, "eigen", "meta.json")
        os.remove(meta)
        self.assertIn("it has no meta.json", self.status("eigen"))
        with open(meta, "w") as f:
            f.write('{"status": "ok"')
        self.assertIn("its meta.json cannot be read", self.status("eigen"))
        os.remove(meta)
        os.mkdir(meta)
        self.assertIn("its meta.json is a directory", self.status("eigen"))
        os.rmdir(meta)
        for status in ("failed", "interrupted"):
            write_json(meta, {"status": status, "signal": "SIGTERM"})
            self.assertEqual(self.status("eigen"), 'its meta.json says status "%s" (SIGTERM): the files beside it '
                                                   'may be partial or from an earlier run' % status)
        write_json(meta, {"status": "ok"})
        later = time.time() + 60
        os.utime(os.path.join(self.results, "eigen", "participation.csv"), (later, later))
        self.assertEqual(Results(self.results).status("eigen"),
                         "participation.csv was written after its meta.json (which a run writes last), so not by "
                         "that run")
        self.assertEqual(self.status("bench"), "")  # bench/run_bench.sh writes none
        # A file meta.json lists (the control study lists its files) that is not there.
        write_json(os.path.join(self.results, "control", "meta.json"),
                   {"status": "ok", "settings": {"files": {"runs.csv": "setting,...", "gone.csv": "a,b"}}})
        self.assertEqual(self.status("control"), "its meta.json lists gone.csv, which is missing")

    def test_a_duplicate_key_in_meta_json_does_not_vouch(self):
        # Issue 37: two "status" keys vouched for the study by the last one.
        meta = os.path.join(self.results, "crossover", "meta.json")
        with open(meta, "w") as f:
            f.write('{"study": "crossover", "status": "failed", "status": "ok"}\n')
        self.assertEqual(self.status("crossover"), 'its meta.json cannot be read (the key "status" appears '
                                                   'twice in one object)')
        self.assertEqual(Results(self.results).meta("crossover"), {})
        # A duplicate in a results JSON file is damage of that file too.
        with open(os.path.join(self.results, "crossover", "summary.json"), "w") as f:
            f.write('{"a": 1, "a": 2}\n')
        res = Results(self.results)
        with self.assertRaises(Exception):
            res.json("crossover", "summary.json")
        self.assertIn("appears twice", str(res.damage["crossover"]["summary.json"]))


class UnwrittenFileTest(PageCase):
    def test_a_file_the_report_cannot_write_is_exit_one_naming_it(self):
        # Issue 37: on a full disk results/advice.csv was not written and the exit code was 0.
        # A folder in its place refuses the rename even to root.
        os.mkdir(os.path.join(self.results, "advice.csv"))
        self.touch_meta()
        err, outs = io.StringIO(), io.StringIO()
        from reportcase import placeholder_figures
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(outs), placeholder_figures():
            code = page.main(["--results", self.results, "--out", self.out])
        self.assertEqual(code, 1, err.getvalue())
        self.assertIn("report written to", outs.getvalue())  # the page itself is there
        last = err.getvalue().strip().splitlines()[-1]
        self.assertTrue(last.startswith("make_report: 1 file(s) could not be written: %s" % os.path.join(
            self.results, "advice.csv")), last)


class DamagedPageTest(PageCase):
    """Each kind of damage in its own study of one results folder, one page: the note at the
    top of the study's section and no number of it in "What we found" or "Use this when"."""

    def test_a_clean_page_has_every_finding_and_no_note(self):
        page_html, _ = self.build(strict=False)
        found = text(section(page_html, "findings"))
        for study, line in FINDING_OF.items():
            self.assertIn(line, found.replace("&#x27;", "'"), study)
        self.assertNotIn("damaged", page_html)
        self.assertNotIn("Left out of this section", page_html)

    def test_damaged_rows_and_values(self):
        r = self.results
        replace_in(os.path.join(r, "eigen", "eigenvalues.csv"), "0,0,-14.0,0", "0,0,nan,0")
        replace_in(os.path.join(r, "work-precision", "points.csv"), "rk4,none,0.01,1e-07,1e-08,100.0",
                   "rk4,none,0.01,1e-07,1e-08,inf")
        with open(os.path.join(r, "scale", "runs.csv")) as f:
            lines = f.read().splitlines(True)
        klu = next(i for i, ln in enumerate(lines) if ",cvode/klu," in ln)
        cells = lines[klu].split(",")
        cells[10] = "flat"  # ms_per_vehicle
        lines[klu] = ",".join(cells)
        with open(os.path.join(r, "scale", "runs.csv"), "w") as f:
            f.writelines(lines)
        t2 = os.path.join(r, "table2", "table2.csv")
        with open(t2) as f:
            body = f.read()
        with open(t2, "w") as f:
            f.write(body[:-12])  # the last row cut mid-way
        hmax = os.path.join(r, "stability", "hmax.csv")
        with open(hmax) as f:
            lines = f.read().splitlines(True)
        with open(hmax, "w") as f:
            f.writelines(lines[:5] + [lines[0]] + lines[5:])
        s = os.path.join(r, "speedup", "summary.json")
        with open(s) as f:
            obj = json.load(f)
        obj["saving_percent"] = "eighty"
        write_json(s, obj)

        page_html, err = self.build(strict=False)
        self.assertNotIn("Traceback", err)
        self.assertNotIn("could not draw", page_html)  # the rows left, every figure drawn
        self.assertIn("<figure", section(page_html, "stability"))
        expect = {
            "eigen": "results/eigen/eigenvalues.csv: 1 damaged row left out of this page (line 2 re = 'nan' is "
                     "not a finite number)",
            "work-precision": "results/work-precision/points.csv: 1 damaged row left out of this page (line 2 "
                              "time_us = 'inf' is not a finite number)",
            "scale": "results/scale/runs.csv: 1 damaged row left out of this page (line %d ms_per_vehicle = "
                     "'flat' is not a number)" % (klu + 1),
            "table2": "results/table2/table2.csv: 1 damaged row left out of this page (line 13 has 9 fields, the "
                      "header 11, and the file ends inside it)",
            "stability": "results/stability/hmax.csv: 1 damaged row left out of this page (line 6 repeats the "
                         "header)",
            "speedup": "results/speedup/summary.json: 1 damaged value left out of this page (saving_percent = "
                       "\"eighty\" is not a number)",
        }
        for study, note in expect.items():
            got = [n.replace("&#x27;", "'").replace("&quot;", '"') for n in notes(section(page_html, study))]
            self.assertTrue(got and got[0].startswith(note), "%s: %s" % (study, got))
        self.assertNotPageHasNumbersOf(page_html, expect)
        advice = text(section(page_html, "advice"))
        self.assertNotIn("12-state model", advice)  # work-precision's points are withheld
        self.assertIn("swarm", advice)  # scale/precision.csv is clean: its rows stay
        self.assertIn("work-precision (results/work-precision/points.csv has damaged values)", advice)

    def assertNotPageHasNumbersOf(self, page_html, withheld):
        found = text(section(page_html, "findings")).replace("&#x27;", "'")
        for study, line in FINDING_OF.items():
            if study in withheld:
                self.assertNotIn(line, found, study)
            else:
                self.assertIn(line, found, study)
        self.assertIn("Left out of this section", found)
        for word in ("eighty", "flat", "nan", "inf "):
            self.assertNotIn(word, found.split("Left out of this section")[0])

    def test_meta_json_missing_invalid_a_directory_failed_interrupted_or_older(self):
        r = self.results
        os.remove(os.path.join(r, "eigen", "meta.json"))
        with open(os.path.join(r, "speedup", "meta.json"), "w") as f:
            f.write("{not json")
        os.remove(os.path.join(r, "scale", "meta.json"))
        os.mkdir(os.path.join(r, "scale", "meta.json"))
        write_json(os.path.join(r, "stability", "meta.json"), {"status": "interrupted", "signal": "SIGTERM"})
        write_json(os.path.join(r, "work-precision", "meta.json"), {"status": "failed", "error": "state blew up"})
        self.touch_meta()
        later = time.time() + 60
        os.utime(os.path.join(r, "table2", "table2.csv"), (later, later))
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            from reportcase import placeholder_figures
            with placeholder_figures():
                path, _ = page.build(r, self.out, strict=False)
        with open(path, encoding="utf-8") as f:
            page_html = f.read()
        expect = {
            "eigen": "This study: it has no meta.json",
            "speedup": "This study: its meta.json cannot be read",
            "scale": "This study: its meta.json is a directory",
            "stability": 'This study: its meta.json says status "interrupted" (SIGTERM)',
            "work-precision": 'This study: its meta.json says status "failed" (state blew up)',
            "table2": "This study: table2.csv was written after its meta.json",
        }
        for study, note in expect.items():
            got = [n.replace("&quot;", '"') for n in notes(section(page_html, study))]
            self.assertTrue(got and got[0].startswith(note), "%s: %s" % (study, got))
            self.assertIn("Its numbers are withheld from", got[0])
            self.assertIn("<figure", section(page_html, study) if study != "scale" else "<figure")
        self.assertNotPageHasNumbersOf(page_html, expect)
        self.assertIn("Left out of this section: ", text(section(page_html, "differ")))
        self.assertIn("it has no meta.json", text(section(page_html, "overview")))
        advice = text(section(page_html, "advice"))
        self.assertNotIn("12-state model", advice)
        self.assertNotIn("swarm (swarm)", advice)
        self.assertIn("tau_m = 0.05 s", advice)  # crossover is fine


class SectionErrorTest(unittest.TestCase):
    def test_an_error_in_one_part_is_one_line_in_its_section(self):
        rep = Report(Results("/nonexistent"), "/tmp", {}, strict=False)

        def part_boom(rep, sec):
            raise RuntimeError("first line\nsecond line")
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            sec = rep.section("eigen", "Eigen", "", [part_boom, lambda rep, sec: sec.add("still here")])
        self.assertEqual(notes("".join(str(p) for p in sec.parts))[:1],
                         ["could not draw boom (RuntimeError: first line second line); check results/eigen or "
                          "rerun `build/quadmr study eigen`"])
        self.assertIn("still here", sec.parts)
        self.assertEqual(len(err.getvalue().splitlines()), 1)

    def test_a_section_that_cannot_render_is_a_note_and_the_page_is_written(self):
        tmp = os.path.join(os.environ.get("TMPDIR", "/tmp"), "quadmr_render_%d" % os.getpid())
        real = page.render_section

        def render(s, rep=None):
            if s.sid == "eigen":
                raise ValueError("bad fragment")
            return real(s, rep)
        page.render_section = render
        try:
            with contextlib.redirect_stderr(io.StringIO()):
                path, _ = page.build(os.path.join(tmp, "none"), tmp, strict=False)
            with open(path, encoding="utf-8") as f:
                html = f.read()
        finally:
            page.render_section = real
            shutil.rmtree(tmp, True)
        self.assertIn("could not render this section (ValueError: bad fragment)", section(html, "eigen"))
        self.assertIn('<h2 id="table2">', html)


class BadOutTest(unittest.TestCase):
    def run_main(self, out):
        err, outs = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(outs):
            code = page.main(["--results", "/nonexistent-results", "--out", out])
        return code, err.getvalue()

    def test_a_read_only_or_invalid_out_is_one_line_naming_out(self):
        tmp = os.path.join(os.environ.get("TMPDIR", "/tmp"), "quadmr_out_%d" % os.getpid())
        os.makedirs(tmp, exist_ok=True)
        try:
            afile = os.path.join(tmp, "file")
            open(afile, "w").close()
            ro = os.path.join(tmp, "ro")
            os.mkdir(ro)
            os.chmod(ro, 0o555)
            if os.access(ro, os.W_OK):  # root writes anywhere: /sys is read-only to root too
                ro = "/sys/quadmr-report-out"
            for out, says in ((afile, "is not a folder"), (os.path.join(afile, "sub"), "cannot write there"),
                              (ro, "cannot write there"), ("", "must name a folder")):
                code, err = self.run_main(out)
                self.assertEqual(code, 2, err)
                self.assertEqual(len(err.splitlines()), 1, err)
                self.assertTrue(err.startswith("make_report: --out" + (" " + out if out else ":")), err)
                self.assertIn(says, err)
                self.assertNotIn("results", err)
        finally:
            os.chmod(os.path.join(tmp, "ro"), 0o755)
            shutil.rmtree(tmp, True)


if __name__ == "__main__":
    unittest.main()
