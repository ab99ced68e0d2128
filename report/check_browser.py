#!/usr/bin/python3
"""The page in a real browser: Debian's chromium, headless, at 1280 px width.

    /usr/bin/python3 -m unittest discover -s report -p 'check_browser.py'   # ctest: Report.BrowserCheck
    QUADMR_REPORT_PAGE=report/out/index.html /usr/bin/python3 report/check_browser.py   # a built page

Fails on a broken image, a horizontal scroll at 1280 px, or an empty section, and writes
a screenshot beside the page.  Without QUADMR_REPORT_PAGE it builds the page from the
synthetic results first.  Skips, saying so, only when chromium is not installed
(scripts/install-deps.sh installs it).
"""

import json
import os
import re
import shutil
import subprocess
import unittest

from reportcase import PageCase

WIDTH = 1280

# Runs after every image has loaded or failed; its verdict goes into the DOM chromium dumps.
PROBE = """<script>
window.addEventListener("load", function () {
  var broken = Array.from(document.images).filter(function (i) {
    return !i.complete || i.naturalWidth === 0; }).map(function (i) { return i.getAttribute("src"); });
  var empty = Array.from(document.querySelectorAll("section")).filter(function (s) {
    var h = s.querySelector("h2"), text = s.innerText.replace(h ? h.innerText : "", "").trim();
    return text.length === 0 || /Nothing to show/.test(text); }).map(function (s) {
    return s.querySelector("h2") ? s.querySelector("h2").id : "?"; });
  var r = {broken: broken, empty: empty, sections: document.querySelectorAll("section").length,
           scrollWidth: document.documentElement.scrollWidth, clientWidth: document.documentElement.clientWidth};
  var pre = document.createElement("pre"); pre.id = "probe-result"; pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
});
</script>"""


def chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def run_chromium(args, timeout=120):
    # --no-sandbox: CI runs as root, where chromium refuses its sandbox.
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--window-size=%d,1000" % WIDTH, "--virtual-time-budget=15000"] + args
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def probe(page_path):
    """Load a copy of the page with PROBE in it; returns the probe's verdict as a dict."""
    with open(page_path, encoding="utf-8") as f:
        html = f.read()
    probe_path = os.path.join(os.path.dirname(page_path), "browser_probe.html")
    with open(probe_path, "w", encoding="utf-8") as f:
        f.write(html.replace("</body>", PROBE + "</body>"))
    try:
        proc = run_chromium(["--dump-dom", "file://" + os.path.abspath(probe_path)])
    finally:
        os.remove(probe_path)
    m = re.search(r'<pre id="probe-result">(.*?)</pre>', proc.stdout, re.S)
    if not m:
        raise AssertionError("chromium gave no probe result (exit %d): %s" % (proc.returncode, proc.stderr[-2000:]))
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))


@unittest.skipIf(chromium() is None, "chromium is not installed: scripts/install-deps.sh installs Debian's "
                 "chromium; without it the page is not checked in a browser")
class BrowserCheck(PageCase):
    def page(self):
        given = os.environ.get("QUADMR_REPORT_PAGE")
        if given:
            return given
        self.build()
        return os.path.join(self.out, "index.html")

    def test_page_has_no_broken_image_no_horizontal_scroll_and_no_empty_section(self):
        path = self.page()
        r = probe(path)
        self.assertGreater(r["sections"], 5, r)
        self.assertEqual(r["broken"], [], "broken images: %s" % r["broken"])
        self.assertEqual(r["empty"], [], "empty sections: %s" % r["empty"])
        self.assertLessEqual(r["scrollWidth"], r["clientWidth"],
                             "the page scrolls sideways at %d px: %s" % (WIDTH, r))

    def test_probe_catches_a_broken_image_a_wide_element_and_an_empty_section(self):
        # The negative control: a probe that never fails would pass every page.
        bad = os.path.join(self.tmp, "bad.html")
        with open(bad, "w") as f:
            f.write('<html><body><section><h2 id="a">A</h2><img src="missing.png"></section>'
                    '<section><h2 id="b">B</h2></section><div style="width:3000px">wide</div></body></html>')
        r = probe(bad)
        self.assertEqual(r["broken"], ["missing.png"])
        self.assertIn("b", r["empty"])
        self.assertGreater(r["scrollWidth"], r["clientWidth"])

    def test_screenshot_at_1280_px(self):
        path = self.page()
        shot = os.path.join(os.path.dirname(path), "screenshot_1280.png")
        proc = run_chromium(["--screenshot=" + shot, "file://" + os.path.abspath(path)])
        self.assertTrue(os.path.isfile(shot) and os.path.getsize(shot) > 0, proc.stderr[-2000:])


if __name__ == "__main__":
    unittest.main()
