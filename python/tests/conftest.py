"""Shared helpers of the quadmr module's tests: the CLI (QUADMR_CLI, set by ctest) and
its CSV, read the way the CLI writes it (17 significant digits, SPEC 6.3)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import quadmr

CLI = os.environ.get("QUADMR_CLI") or str(pathlib.Path(__file__).resolve().parents[2] / "build" / "quadmr")


def run_cli(*args):
    """(exit code, stdout, stderr) of `quadmr ARGS...` (an argument vector, no shell)."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def cli_csv(tmp_path, sets):
    """The CLI's simulate CSV for these --set strings: (header, rows of text cells)."""
    out = tmp_path / "cli.csv"
    args = ["simulate", "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    code, _, err = run_cli(*args)
    text = out.read_text().splitlines()
    return code, err, text[0].split(","), [line.split(",") for line in text[1:]]


def fmt17(v):
    """A number as the CLI prints it (output/csv.cc FormatNumber: %.17g, nan/inf spelled)."""
    if np.isnan(v):
        return "nan"
    if np.isinf(v):
        return "inf" if v > 0 else "-inf"
    return "%.17g" % v


@pytest.fixture
def cli_available():
    if not os.path.exists(CLI):
        pytest.fail(f"the quadmr CLI is not built at {CLI} (set QUADMR_CLI)")
    return CLI


__all__ = ["CLI", "run_cli", "cli_csv", "fmt17", "quadmr"]
