"""models(), integrators(), partitions(), studies(): what `quadmr list` shows."""

import re

import pytest

import quadmr
from conftest import run_cli


@pytest.fixture(scope="module")
def listing(cli_available=None):
    code, out, err = run_cli("list")
    assert code == 0, err
    return out


def test_models_are_those_of_quadmr_list(listing):
    models = quadmr.models()
    section = listing.split("airframes:")[0]
    listed = [line.strip().split(":")[0] for line in section.splitlines() if line.startswith("  ") and not line.startswith("   ")]
    assert list(models) == listed
    for name, m in models.items():
        assert f"  {name}: {m['description']}\n" in listing
        if "block_states" not in m:
            assert f"    states: {', '.join(m['states'])}\n" in listing
        for p, fast in m["partitions"].items():
            assert f"      {p}: {{{', '.join(fast)}}}\n" in listing
        for s, sc in m["scenarios"].items():
            assert f"      {s}: {sc['description']}; t in [" in listing
        assert f"default {m['default_partition']}" in listing


def test_integrators_with_parameters_and_traits(listing):
    integrators = quadmr.integrators()
    for name, i in integrators.items():
        assert f"  {name}: {i['description']}\n    parameters: {', '.join(i['parameters'])}; " \
               f"defaults: {i['defaults']}\n" in listing
    assert integrators["rk4"]["traits"]["order"] == 4 and integrators["rk4"]["traits"]["fixed_step"]
    assert integrators["cvode"]["traits"]["adaptive"] and integrators["cvode"]["traits"]["implicit"]
    assert integrators["arkode-mri"]["traits"]["multirate"]
    assert not integrators["arkode-mri"]["traits"]["hand_written"]


def test_partitions_of_a_model_and_an_unknown_model():
    assert quadmr.partitions("quadrotor")["paper"] == ["vx", "vy", "q", "r"]
    valid = ", ".join(sorted(quadmr.models()))  # the registry's names, not a list kept here
    with pytest.raises(ValueError, match=r"^model: unknown value 'nope' \(valid: %s\)$" % re.escape(valid)):
        quadmr.partitions("nope")


def test_studies_and_airframes(listing):
    for name, s in quadmr.studies().items():
        assert f"  {name}: {s['description']}\n" in listing
    assert quadmr.airframes()["bebop2"]["m"] == 0.4875
