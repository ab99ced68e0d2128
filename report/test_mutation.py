#!/usr/bin/python3
"""A seeded mutation loop over the report's loaders (issue 26; Debian has no Python
fuzzer): random damage to the synthetic results' CSV and JSON files, a few thousand
cases.  No exception but ResultProblem escapes a loader, and every damaged value (as
loading.py defines damage) is flagged on its line or key."""

import csv
import io
import json
import os
import random
import shutil
import string
import tempfile
import unittest

import numpy as np

from quadmr_report.loading import FINITE, NUMERIC_KEY, PLUS_INF, TEXT_COLUMNS, ResultProblem, Results, Table
from synthetic import synthetic_results

SEED = 26
CSV_CASES = 2400
JSON_CASES = 600
BAD_NUMBERS = ["nan", "NaN", "inf", "-inf", "1e999", "", "eighty", "0x1F", "1.2.3", "--1", "1,5", "n/a"]


def join(cells, eol):
    buf = io.StringIO()
    csv.writer(buf, lineterminator=eol).writerow(cells)
    return buf.getvalue()


def numeric_columns(tbl):
    """Columns every cell of which is a finite number in the clean file."""
    out = []
    for c in tbl.columns:
        try:
            if c not in TEXT_COLUMNS and np.isfinite(np.array(tbl.text(c), dtype=float)).all():
                out.append(c)
        except ValueError:
            pass
    return out


class Corpus:
    def __init__(self, root):
        self.csv, self.json = {}, {}
        for study in sorted(os.listdir(root)):
            for f in sorted(os.listdir(os.path.join(root, study))):
                path = os.path.join(root, study, f)
                with open(path, newline="") as fh:
                    text = fh.read()
                name = "%s/%s" % (study, f)
                if f.endswith(".csv") and len(text) < 100000:
                    tbl = Table.parse(text, name)
                    assert not tbl.damaged, (name, tbl.damaged)  # the clean corpus is clean
                    self.csv[name] = (text, tbl)
                elif f.endswith(".json") and f != "meta.json":
                    self.json[name] = text


def checked_columns(name, tbl):
    """The columns where a bad number must be flagged: FINITE's for the file, and every
    numeric column of a file with enough rows to tell a numeric column from a text one."""
    fin = FINITE.get(name, ())
    nums = numeric_columns(tbl)
    must = [c for c in nums if fin == "*" or c in fin]
    words = nums if len(tbl) >= 5 else must
    return must, words


class MutationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="quadmr_mutation_")
        synthetic_results(os.path.join(cls.tmp, "clean"))
        cls.corpus = Corpus(os.path.join(cls.tmp, "clean"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)

    def load(self, name, text, kind):
        """Results.table / .json on the text; ResultProblem is the only exception allowed."""
        study, f = name.split("/")
        folder = os.path.join(self.tmp, "m", study)
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, f), "w", newline="", encoding="utf-8", errors="surrogatepass") as fh:
            fh.write(text)
        res = Results(os.path.join(self.tmp, "m"))
        try:
            got = res.table(study, f) if kind == "csv" else res.json(study, f)
        except ResultProblem:
            got = None
        return got, res.damage.get(study, {}).get(f, [])

    def test_csv_damage_is_flagged_on_its_line(self):
        rng = random.Random(SEED)
        names = sorted(self.corpus.csv)
        counts = {}
        for case in range(CSV_CASES):
            name = rng.choice(names)
            text, tbl = self.corpus.csv[name]
            lines = text.splitlines(True)
            eol = "\r\n" if lines[0].endswith("\r\n") else "\n"
            kind = rng.choice(["finite", "word", "cut", "header", "fields", "garbage"])
            rows = len(lines) - 1
            i = rng.randrange(1, rows + 1)  # a data line (0 is the header)
            cells = next(csv.reader([lines[i].rstrip("\r\n")]))
            expect = None
            must, words = checked_columns(name, tbl)
            status = tbl.columns.index("status") if "status" in tbl.columns else None
            if kind == "finite":
                if not must or (status is not None and cells[status] not in ("ok", "")):
                    continue
                col, bad = rng.choice(must), rng.choice(BAD_NUMBERS)
                if col in PLUS_INF.get(name, ()) and bad in ("inf", "1e999"):
                    bad = "nan"  # +inf is a value of rho (a step that blows up)
                cells[tbl.columns.index(col)] = bad
                lines[i], expect = join(cells, eol), i + 1
            elif kind == "word":
                if not words:
                    continue
                cells[tbl.columns.index(rng.choice(words))] = "".join(rng.choice(string.ascii_letters) for _ in range(5))
                lines[i], expect = join(cells, eol), i + 1
            elif kind == "header":
                lines.insert(i, lines[0])
                expect = i + 1
            elif kind == "fields":
                lines[i] = join(cells + ["x"] if rng.random() < 0.5 or len(cells) < 2 else cells[:-1], eol)
                expect = i + 1
            elif kind == "cut":
                start = len(lines[0])
                cut = rng.randrange(start + 1, len(text))
                mutated = text[:cut]
                if not mutated.endswith(("\n", "\r")):
                    expect = mutated.count("\n") + 1
                lines = [mutated]
            else:  # a few random characters anywhere: only no exception but ResultProblem
                chars = list(text)
                for _ in range(rng.randint(1, 3)):
                    pos = rng.randrange(len(chars))
                    op = rng.random()
                    junk = rng.choice(['"', "\0", ",", "\n", "\ufeff", "é", "\\", "'", "\r", "nan", "\udcff"])
                    if op < 0.4:
                        chars.insert(pos, junk)
                    elif op < 0.7:
                        del chars[pos]
                    else:
                        chars[pos] = junk
                lines = ["".join(chars)]
            mutated = "".join(lines)
            got, damage = self.load(name, mutated, "csv")
            counts[kind] = counts.get(kind, 0) + 1
            if expect is not None:
                flagged = [int(w.split()[1]) for w, _ in damage]
                self.assertIn(expect, flagged, "case %d (%s) %s: line %d not flagged; damage %s" % (
                    case, kind, name, expect, damage))
                if got is not None:
                    self.assertEqual(len(got) + len(damage), mutated.count("\n") + (not mutated.endswith("\n")) - 1,
                                     "case %d: rows kept + damaged != data lines" % case)
        self.assertGreater(sum(counts.values()), CSV_CASES * 0.8, counts)

    def test_json_damage_is_flagged_at_its_key(self):
        rng = random.Random(SEED + 1)
        names = sorted(self.corpus.json)
        for case in range(JSON_CASES):
            name = rng.choice(names)
            obj = json.loads(self.corpus.json[name])
            leaves = []

            def walk(o, path):
                if isinstance(o, dict):
                    for k, v in o.items():
                        walk(v, path + (k,))
                elif isinstance(o, list):
                    for j, v in enumerate(o):
                        walk(v, path + (j,))
                elif isinstance(o, (int, float)) and not isinstance(o, bool):
                    leaves.append(path)
            walk(obj, ())
            kind = rng.choice(["nonfinite", "string", "garbage"])
            expect = None
            if kind != "garbage" and leaves:
                path = rng.choice(leaves)
                key = path[-1]
                if kind == "string" and (isinstance(key, int) or not NUMERIC_KEY.search(key)):
                    continue
                value = rng.choice([float("nan"), float("inf"), -float("inf")]) if kind == "nonfinite" else \
                    rng.choice(["eighty", "", "1e3", True])
                target = obj
                for p in path[:-1]:
                    target = target[p]
                target[key] = value
                where = ""
                for p in path:  # as scrub_json names it
                    where = "%s[%d]" % (where, p) if isinstance(p, int) else ("%s.%s" % (where, p) if where else p)
                text, expect = json.dumps(obj), where
            else:
                text = self.corpus.json[name]
                pos = rng.randrange(len(text))
                text = rng.choice([text[:pos], text[:pos] + rng.choice(["NaN", "}", '"', "\0", "[" * 5000]) + text[pos:],
                                   '{"a": %s1%s}' % ("[" * 980, "]" * 980)])  # parses, deeper than the stack
            got, damage = self.load(name, text, "json")
            if expect is not None:
                self.assertIn(expect, [w for w, _ in damage], "case %d %s: %s" % (case, name, damage))


    def test_a_key_twice_in_one_object_is_damage_of_the_file(self):
        # Issue 37: a JSON object holding a key twice was read by its last value.  Each JSON
        # file of the corpus, a key of a random object of it given again with another value:
        # the file is refused whole (the damage says so), never read by either value.
        rng = random.Random(SEED + 2)
        names = sorted(self.corpus.json)
        self.assertGreater(len(names), 0)
        for name in names:
            obj = json.loads(self.corpus.json[name])
            objects = []

            def walk(o):
                if isinstance(o, dict):
                    if o:
                        objects.append(o)
                    for v in o.values():
                        walk(v)
                elif isinstance(o, list):
                    for v in o:
                        walk(v)
            walk(obj)
            if not objects:
                continue
            target = rng.choice(objects)
            key = rng.choice(sorted(target))
            marker = "__duplicate_%d__" % rng.randrange(10 ** 6)
            target[key] = marker
            text = json.dumps(obj)
            at = text.index(json.dumps(marker))
            # The key again, just before its own entry: {"k": 1, "k": "__duplicate__"}.
            start = text.rindex(json.dumps(key) + ":", 0, at)
            text = text[:start] + json.dumps(key) + ": 1, " + text[start:]
            got, damage = self.load(name, text, "json")
            self.assertIsNone(got, (name, key))
            self.assertIn("appears twice", str(damage), (name, key, damage))


# The damage to a row behind "What we found" (issue 37): the crossover's headline rows
# (bands.csv, error and time_us, verdict multirate: the "Multirate pays ... by 2x" sentence).
FINDING_DAMAGE = [("factor", ""), ("factor", "1e999"), ("factor", "-2.0"), ("factor", "0"), ("factor", "1e300"),
                  ("factor", "eighty"), ("tau_m", "-0.002"), ("tau_m", "0"), ("best_multirate_cost", "-500"),
                  ("extra", "x"), ("comma", None)]
FINDING_CASES = 8  # reports built (two sections each); every kind is checked on the table


class FindingsMutationTest(unittest.TestCase):
    """A damaged row behind a finding removes the sentence it fed, with the note."""

    SENTENCE = "Multirate pays: it beats the best single-rate method"

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="quadmr_findings_mutation_")
        cls.clean = os.path.join(cls.tmp, "clean")
        synthetic_results(cls.clean)
        with open(os.path.join(cls.clean, "crossover", "bands.csv"), newline="") as f:
            cls.text = f.read()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)

    def mutate(self, rng, kind, value):
        lines = self.text.splitlines(True)
        header = next(csv.reader([lines[0]]))
        behind = [i for i, ln in enumerate(lines[1:], 1)
                  if ",error,time_us," in ln and ",multirate," in ln]
        i = rng.choice(behind)
        cells = next(csv.reader([lines[i].rstrip("\n")]))
        if kind == "extra":
            cells.append(value)
        elif kind == "comma":  # a comma decimal: one field more
            cells[header.index("factor")] = cells[header.index("factor")].replace(".", ",")
        else:
            cells[header.index(kind)] = value
        lines[i] = join(cells, "\n")
        return "".join(lines), i + 1

    def test_every_kind_of_damage_flags_its_row(self):
        rng = random.Random(SEED + 37)
        for kind, value in FINDING_DAMAGE:
            text, line = self.mutate(rng, kind, value)
            tbl = Table.parse(text, "crossover/bands.csv")
            self.assertIn(line, [ln for ln, _ in tbl.damaged], (kind, value, tbl.damaged))

    def test_a_damaged_row_behind_the_findings_removes_its_sentence(self):
        import re
        from reportcase import placeholder_figures
        from quadmr_report import page
        from quadmr_report.core import Report
        from quadmr_report.sections.findings import part_findings
        with open(os.path.join(page.HERE, "paper_data.json")) as f:
            paper = json.load(f)

        def findings_and_crossover(results):
            """The two sections alone (the whole page takes seconds): the crossover's, which
            leaves the finding in rep.facts, and "What we found"."""
            for study in os.listdir(results):  # meta.json newer than the files (not stale)
                meta = os.path.join(results, study, "meta.json")
                if os.path.isfile(meta):
                    os.utime(meta)
            rep = Report(Results(results), os.path.join(self.tmp, "out"), paper)
            os.makedirs(rep.out, exist_ok=True)
            with placeholder_figures():
                rep.section(*next(s for s in page.SECTIONS if s[0] == "crossover"))
                rep.section("findings", "What we found", "", [part_findings])

            def text(sec):
                return " ".join(re.sub(r"<[^>]+>", " ", page.render_section(sec)[0]).split())
            by_id = {sec.sid: sec for sec in rep.sections}
            return text(by_id["findings"]), text(by_id["crossover"])

        found, _ = findings_and_crossover(self.clean)
        self.assertIn(self.SENTENCE, found)  # the clean page has it: its absence below means something
        rng = random.Random(SEED + 38)
        for case in range(FINDING_CASES):
            kind, value = rng.choice(FINDING_DAMAGE)
            text, line = self.mutate(rng, kind, value)
            results = os.path.join(self.tmp, "case%d" % case)
            shutil.copytree(self.clean, results)
            with open(os.path.join(results, "crossover", "bands.csv"), "w", newline="") as f:
                f.write(text)
            found, crossover = findings_and_crossover(results)
            self.assertNotIn(self.SENTENCE, found, (case, kind, value))
            self.assertIn("results/crossover/bands.csv: 1 damaged row left out of this page (line %d" % line,
                          crossover, (case, kind, value))
            shutil.rmtree(results)


if __name__ == "__main__":
    unittest.main()
