"""The README's examples run (issue 37, item 8).

Every fenced ```sh and ```python block of README.md carries a marker on the line before
its opening fence, which this test reads:

    <!-- readme-test: run -->              run as written (short settings: --quick)
    <!-- readme-test: run, except 'TEXT': REASON -->
                                           run, but the lines holding TEXT, for REASON
    <!-- readme-test: skip: REASON -->     not run here, for REASON (MPI, the full job, ...)

A block without a marker fails the test, so a new example is either run or says why
not.  A run block runs in a fresh folder holding `build` (the build folder of the CLI
under test), the source folders the examples name, and an empty `my.toml` (the CLI's
--config example): a shell block as one `bash -e` script (a non-zero exit of any line
fails), a Python block as one /usr/bin/python3 program (an exception fails).  In a
shell block the optional `[--quick]` is taken; any other `[...]` placeholder fails (a
run block must be runnable as written).  The skipped blocks and their reasons are
printed (pytest -rs lists them), and so are the lines left out."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
CLI = os.environ.get("QUADMR_CLI") or str(ROOT / "build" / "quadmr")
MARKER = re.compile(r"^<!--\s*readme-test:\s*(run(?:, except '([^']+)': (.+?))?|skip:\s*(.+?))\s*-->\s*$")
FENCE = re.compile(r"^```(\w*)\s*$")
# Per block: a generous bound, far above what a quick example takes (a few seconds to
# about 25 s for `quadmr report` on a loaded machine); a hung example fails, not the suite.
TIMEOUT_S = 120


def blocks():
    """(line of the opening fence, language, text, marker or None) of every fenced block."""
    lines = README.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m and m.group(1):
            start, lang = i + 1, m.group(1)
            j = i + 1
            while j < len(lines) and lines[j].rstrip() != "```":
                j += 1
            marker = MARKER.match(lines[i - 1]) if i > 0 else None
            out.append((start, lang, "\n".join(lines[i + 1:j]), marker))
            i = j + 1
        else:
            i += 1
    return out


EXAMPLES = [b for b in blocks() if b[1] in ("sh", "python")]


def test_every_shell_and_python_block_is_marked_run_or_skip_with_a_reason():
    unmarked = [f"README.md:{line} ({lang})" for line, lang, _, marker in EXAMPLES if marker is None]
    assert not unmarked, "blocks without a readme-test marker: " + ", ".join(unmarked)
    runs = [b for b in EXAMPLES if b[3].group(1).startswith("run")]
    # The run blocks: the command line, the Python one-liner and the Python program.
    assert len(runs) >= 3, [f"README.md:{b[0]}" for b in runs]
    assert {b[1] for b in runs} == {"sh", "python"}


def shell_script(text, line, except_text=None):
    # Continuations joined, so that a placeholder check sees whole commands.
    script = text.replace("\\\n", " ")
    if except_text:
        kept = [c for c in script.splitlines() if except_text not in c]
        assert len(kept) < len(script.splitlines()), f"README.md:{line}: no line holds {except_text!r}"
        script = "\n".join(kept)
    script = script.replace("[--quick]", "--quick")
    for k, command in enumerate(script.splitlines()):
        code = command.split("#", 1)[0]
        if re.search(r"\s\[[^\]]*\]", code):
            pytest.fail(f"README.md:{line}: a placeholder in a run block: {command.strip()}")
    return "set -e -o pipefail\n" + script + "\n"


@pytest.fixture
def workdir(tmp_path):
    build = pathlib.Path(CLI).resolve().parent
    (tmp_path / "build").symlink_to(build)
    for name in ("examples", "scripts", "bench", "report"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "my.toml").write_text("")  # the --config example's file: every default
    return tmp_path


@pytest.mark.parametrize("line,lang,text,marker", EXAMPLES,
                         ids=[f"README.md:{b[0]}-{b[1]}" for b in EXAMPLES])
def test_a_readme_example_runs(line, lang, text, marker, workdir):
    if marker is None:
        pytest.fail("no readme-test marker (see the test above)")
    if not marker.group(1).startswith("run"):
        pytest.skip(f"README.md:{line}: {marker.group(4)}")
    if marker.group(2):
        print(f"README.md:{line}: lines with {marker.group(2)!r} not run: {marker.group(3)}")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    if lang == "sh":
        command = ["bash", "-c", shell_script(text, line, marker.group(2))]
    else:
        command = [sys.executable, "-c", text]
    p = subprocess.run(command, cwd=workdir, env=env, capture_output=True, text=True,
                       timeout=TIMEOUT_S)
    assert p.returncode == 0, (f"README.md:{line} ({lang}) exit {p.returncode}:\n"
                               f"{p.stdout[-2000:]}\n{p.stderr[-3000:]}")
