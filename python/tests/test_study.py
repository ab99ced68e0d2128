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


def test_advise_is_there_or_says_it_is_not():
    if hasattr(quadmr._core, "advise"):
        pytest.skip("advise is bound: its own tests cover it")
    with pytest.raises(NotImplementedError, match="no `quadmr advise`"):
        quadmr.advise(model="quadrotor")
