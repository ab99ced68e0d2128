"""quadmr.advise as `quadmr advise`: the verdict in full-RHS equivalents beside wall time
(issue 32 item 2) and the confirmation fields the CLI's advice.csv has."""

import csv
import math

import quadmr


def test_advise_gives_rhs_equivalents_and_the_confirmation_the_cli_writes(tmp_path):
    r = quadmr.advise("linear2", 1e-3, budget=4, out=tmp_path, progress=False)
    lines = r["lines"]
    best = lines[0]
    assert r["best"] == best["label"] and best["rank"] == 1
    # The recommendation's runnable setting, run once more, and the command that runs it.
    assert best["confirmed_status"] in ("confirmed", "fallback")
    assert r["confirmed_status"] == best["confirmed_status"]
    assert r["command"] == best["command"]
    assert best["command"].startswith("quadmr simulate --set model=linear2 ")
    assert best["confirmed_error"] <= 1e-3
    assert best["confirmed_rhs_equivalents"] > 0
    assert all(l["command"] == "" for l in lines[1:])
    # In full-RHS equivalents: ranks 1, 2, ... by the count at the target, esdirk's factor
    # over a line the ratio of the two counts.
    reached = sorted((l for l in lines if l["rhs_rank"] > 0), key=lambda l: l["rhs_rank"])
    assert [l["rhs_rank"] for l in reached] == list(range(1, len(reached) + 1))
    assert r["best_in_rhs"] == reached[0]["label"]
    costs = [l["rhs_equivalents"] for l in reached]
    assert costs == sorted(costs)
    esdirk = next(l for l in lines if l["method"] == "esdirk")
    for l in reached:
        assert math.isclose(l["rhs_factor_over_esdirk"], esdirk["rhs_equivalents"] / l["rhs_equivalents"],
                            rel_tol=1e-12)
    # The same numbers as the CLI's files: advice.csv, row by row.
    with open(tmp_path / "advise" / "advice.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["method"] for row in rows] == [l["label"] for l in lines]
    assert rows[0]["command"] == best["command"]
    assert rows[0]["confirmed_status"] == best["confirmed_status"]
    for row, l in zip(rows, lines):
        if l["rhs_rank"] > 0:
            assert math.isclose(float(row["rhs_equivalents"]), l["rhs_equivalents"], rel_tol=1e-12)
