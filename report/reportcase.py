"""The base of the tests that build the whole page from a synthetic results folder."""

import atexit
import contextlib
import io
import json
import os
import re
import shutil
import tempfile
import unittest

import matplotlib.figure
import matplotlib.image
import numpy as np

from quadmr_report import page
from quadmr_report.core import Report, Section
from quadmr_report.loading import Results
from synthetic import synthetic_results

HERE = os.path.dirname(os.path.abspath(__file__))


def render_part(results, out, part, sid="crossover", title="Where multirate pays"):
    """One part of a section rendered alone from a results folder (strict): (Report, its HTML)."""
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(HERE, "paper_data.json")) as f:
        rep = Report(Results(results), out, json.load(f), strict=True)
    sec = Section(sid, title)
    rep.attempt(sec, part)
    return rep, page.render_section(sec)[0]


def images(page, out):
    return [os.path.join(out, src) for src in re.findall(r'<img src="([^"]+)"', page)]



def _tiny_png():
    buf = io.BytesIO()
    matplotlib.image.imsave(buf, np.zeros((1, 1)), format="png")
    return buf.getvalue()


# A 1x1 PNG: what a figure is saved as in tests that read the page's text, not its pixels.
TINY_PNG = _tiny_png()


@contextlib.contextmanager
def placeholder_figures():
    """Figures are drawn (their code runs) but saved as a tiny placeholder: rendering is
    ~90 % of a page build, and these tests read text.  The complete page (BuiltPageCase)
    and the browser check keep real figures."""
    real = matplotlib.figure.Figure.savefig

    def save(fig, fname, *args, **kwargs):
        with open(fname, "wb") as f:
            f.write(TINY_PNG)
    matplotlib.figure.Figure.savefig = save
    try:
        yield
    finally:
        matplotlib.figure.Figure.savefig = real


class PageCase(unittest.TestCase):
    """A fresh synthetic results folder per test, and helpers to build and read the page
    (figures saved as placeholders unless real_figures)."""

    real_figures = False

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="quadmr_report_")
        self.results = os.path.join(self.tmp, "results")
        self.out = os.path.join(self.tmp, "out")
        synthetic_results(self.results)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def touch_meta(self):
        """meta.json newer than every file, as after a run: a test that rewrites a study's
        file after setUp has not made it stale (the report checks, SPEC 6.5)."""
        for study in os.listdir(self.results) if os.path.isdir(self.results) else ():
            meta = os.path.join(self.results, study, "meta.json")
            if os.path.isfile(meta):
                os.utime(meta)

    def build(self, strict=True):
        self.touch_meta()
        err = io.StringIO()
        figures = contextlib.nullcontext() if self.real_figures else placeholder_figures()
        with contextlib.redirect_stderr(err), figures:
            path, _ = page.build(self.results, self.out, svg=False, strict=strict)
        with open(path, encoding="utf-8") as f:
            return f.read(), err.getvalue()

    def assertInPage(self, text, page):
        # assertIn would print the whole page on failure.
        self.assertTrue(text in page, "%r not in the page" % text)

    def assertNotInPage(self, text, page):
        self.assertFalse(text in page, "%r in the page" % text)

    def assertImagesExist(self, page):
        imgs = images(page, self.out)
        self.assertTrue(imgs, "no figure in the page")
        for img in imgs:
            self.assertTrue(os.path.isfile(img), img)
            self.assertGreater(os.path.getsize(img), 0, img)


_BUILT = {}


def _built_page():
    """The complete synthetic page, built once per test process and shared by every
    BuiltPageCase (a full build costs seconds to minutes on a busy machine)."""
    if not _BUILT:
        tmp = tempfile.mkdtemp(prefix="quadmr_report_")
        atexit.register(shutil.rmtree, tmp, True)
        results, out = os.path.join(tmp, "results"), os.path.join(tmp, "out")
        synthetic_results(results)
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            path, _ = page.build(results, out, svg=False, strict=True)
        with open(path, encoding="utf-8") as f:
            _BUILT.update(tmp=tmp, results=results, out=out, page=f.read(), err=err.getvalue())
    return _BUILT


class BuiltPageCase(unittest.TestCase):
    """The page built once from the complete synthetic results, for tests that only read it
    (they must not change its files)."""

    @classmethod
    def setUpClass(cls):
        b = _built_page()
        cls.tmp, cls.results, cls.out, cls.page, cls.err = b["tmp"], b["results"], b["out"], b["page"], b["err"]

    assertInPage = PageCase.assertInPage
    assertNotInPage = PageCase.assertNotInPage
    assertImagesExist = PageCase.assertImagesExist
