"""Every shipped scenario, and the paper's under each law, environment, integrator and
decorator, reproduces its recorded run (tests/data/record_reference.py) to 1e-12."""

from __future__ import annotations

import numpy as np
import pytest
import record_reference
import tomllib

from helpers import ROOT

SHIPPED = sorted(  # pinforce's plant's; a MuJoCo variant is held to its twin by tests/plants
    p.name
    for p in (ROOT / "examples" / "scenarios").glob("*.toml")
    if tomllib.loads(p.read_text()).get("plant", {}).get("type", "pinforce") == "pinforce"
)


def test_every_shipped_scenario_has_a_reference_run() -> None:
    recorded = {file for file, overrides, _ in record_reference.RUNS.values() if not overrides}
    assert recorded == set(SHIPPED)


@pytest.mark.parametrize("label", list(record_reference.RUNS))
def test_the_run_reproduces_its_reference(label: str) -> None:
    result = record_reference.run(label)
    assert result.status == "completed", result.message
    arrays = result.arrays()
    with np.load(record_reference.REFERENCE) as ref:
        stride = int(ref[f"{label}/stride"])
        names = [key.split("/", 1)[1] for key in ref.files if key.startswith(f"{label}/")]
        names.remove("stride")
        assert {"t", "q", "v", "X", "Xd", "U", "F"} <= set(names)
        for name in names:
            expected, got = ref[f"{label}/{name}"], arrays[name][::stride]
            assert got.shape == expected.shape, name
            scale = max(1.0, float(np.abs(expected).max()))
            np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-12 * scale, err_msg=name)


def test_a_law_records_the_terms_it_names() -> None:
    """Law (8) keeps sigma in trajectory.npz; impedance records its own terms and no sigma."""
    robust = record_reference.run("rk4_held_paper_model").arrays()
    assert {"U_pd", "U_robust", "sigma", "V"} <= set(robust)
    impedance = record_reference.run("paper_impedance_nofb").arrays()
    assert {"U_task", "H"} <= set(impedance) and not {"sigma", "U_robust", "V"} & set(impedance)
