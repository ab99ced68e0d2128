"""quadmr.study as `quadmr study`: the same files, the same messages."""

import json

import pytest

import quadmr
from conftest import run_cli


def test_study_writes_what_the_cli_writes(tmp_path, cli_available):
    sets = ["model=kpr"]
    code, _, err = run_cli("study", "stability", "--quick", "--out", str(tmp_path / "cli"),
                           *sum((["--set", s] for s in sets), []))
    assert code == 0, err
    out = quadmr.study("stability", out=tmp_path / "py", quick=True, progress=False, sets=sets)
    assert out == (tmp_path / "py").resolve()
    cli_files = sorted(p.name for p in (tmp_path / "cli" / "stability").iterdir())
    assert sorted(p.name for p in (out / "stability").iterdir()) == cli_files
    for name in cli_files:
        if name.endswith(".csv"):  # no timing columns in the stability study
            assert (out / "stability" / name).read_text() == (tmp_path / "cli" / "stability" / name).read_text()
    meta = json.loads((out / "stability" / "meta.json").read_text())
    assert meta["status"] == "ok"


@pytest.mark.parametrize("args,kwargs", [
    (["nope"], dict(name="nope")),
    (["eigen", "--set", "eigen.bogus=1"], dict(name="eigen", **{"eigen.bogus": 1})),
])
def test_bad_study_input_raises_with_the_clis_line(tmp_path, cli_available, args, kwargs):
    code, _, err = run_cli("study", *args, "--out", str(tmp_path))
    assert code == 2
    line = err.strip().splitlines()[-1]
    with pytest.raises(ValueError) as raised:
        quadmr.study(out=tmp_path, quick=True, progress=False, **kwargs)
    assert "quadmr: " + str(raised.value) == line


def test_advise_is_bound_where_the_build_has_it(tmp_path, cli_available):
    _, usage, _ = run_cli("--help")
    if "\n  advise " not in usage:  # this build has no `quadmr advise`: neither has the module
        assert not hasattr(quadmr._core, "advise")
        with pytest.raises(NotImplementedError, match="no `quadmr advise`"):
            quadmr.advise("kpr", 1e-3)
        return
    code, _, err = run_cli("advise", "--model", "nope", "--error", "1e-3", "--out", str(tmp_path))
    assert code == 2
    with pytest.raises(ValueError) as raised:
        quadmr.advise("nope", 1e-3)
    assert "quadmr: " + str(raised.value) == err.strip().splitlines()[-1]
    advice = quadmr.advise("kpr", 1e-4, metric="global", budget=10, out=tmp_path, progress=False)
    assert advice["answer"] and advice["lines"] and (tmp_path / "advise" / "advice.csv").exists()
    assert advice["best"] is None or advice["best"] == advice["lines"][0]["label"]
    # The runs the budget cut (issue 37), named in the answer when there are any.
    assert isinstance(advice["cut_by_budget"], list)
    assert ("The budget cut" in advice["answer"]) == bool(advice["cut_by_budget"])
    # A line not reached says which kind (never that accurate / no usable points).
    for line in advice["lines"]:
        if line["reached"]:
            assert line["not_reached_kind"] == ""
        elif line["not_reached_kind"] == "":
            assert line["verdict"] == "not reached"  # a line the budget left unrun
        assert set(line["dominance"]) == set(line["factor"])
