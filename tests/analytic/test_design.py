"""Design quantities of Section 5.5 and the parameter studies."""

from __future__ import annotations

import pytest

from analytic import (
    Specimen,
    SpecimenError,
    design_for_thickness,
    first_slip_load,
    parameter_study,
    slipped_count,
    stiffness_ratio,
)


@pytest.mark.parametrize("n", [1, 2, 8, 13, 20, 100])
def test_stiffness_ratio_is_n_squared(n):
    assert stiffness_ratio(Specimen(n_layers=n)) == pytest.approx(n**2)


def test_hundred_layers_in_a_centimetre():
    """Section 5.5: 100 layers of 0.1 mm (1 cm) give four orders of magnitude."""
    d = design_for_thickness(10.0, Specimen(), thickness=0.1)
    assert d.n_layers == 100
    assert d.stiffness_ratio == pytest.approx(1e4)
    assert d.stack_thickness == pytest.approx(10.0)
    assert d.first_slip_load == pytest.approx(4 * 0.55 * 0.068 * 60 * 0.1 * 100 / 3)


def test_design_errors():
    with pytest.raises(SpecimenError, match="budget"):
        design_for_thickness(-1.0, Specimen())
    with pytest.raises(SpecimenError, match="thickness"):
        design_for_thickness(1.0, Specimen(), thickness=0.0)
    with pytest.raises(SpecimenError, match="thinner than one layer"):
        design_for_thickness(0.05, Specimen(), thickness=0.1)


def test_parameter_study_rows():
    rows = parameter_study(Specimen(), "n_layers", [8, 12, 16, 20])
    assert [r["n_layers"] for r in rows] == [8, 12, 16, 20]
    assert rows[0]["energy_clamped_Nmm"] == pytest.approx(0.0, abs=1e-12)
    assert rows[0]["slipped_interfaces_at_8mm_clamped"] == 0
    # Fig. 5b: at a given deflection the stiffer (clamped) model has more interfaces in slip
    last = rows[-1]
    assert 0 < last["slipped_interfaces_at_8mm_ss"] < last["slipped_interfaces_at_8mm_clamped"]
    assert last["slipped_interfaces_at_8mm_clamped"] < 19
    for r in rows[1:]:
        assert r["load_at_8mm_clamped_N"] > r["load_at_8mm_ss_N"]
    with pytest.raises(ValueError, match="parameter"):
        parameter_study(Specimen(), "colour", [1])


def test_every_physical_study_column_carries_its_unit():
    """The value in the unit its column names (the pressure in kPa, as the report's study
    tables), the loads in N, stiffnesses in N/mm, energies in N mm; counts and ratios bare."""
    p = parameter_study(Specimen(), "pressure", [0.024, 0.068])
    assert [r["pressure_kPa"] for r in p] == [24.0, 68.0]  # no round-off of the kPa
    assert "pressure" not in p[0]
    assert p[1]["first_slip_load_N"] == pytest.approx(first_slip_load(Specimen(pressure=0.068)))
    units = ("_N", "_mm", "_N_per_mm", "_Nmm", "_kPa")
    bare = {"slipped_interfaces_at_8mm_clamped", "slipped_interfaces_at_8mm_ss"}
    assert all(k.endswith(units) or k in bare for k in p[0]), sorted(p[0])
    assert parameter_study(Specimen(), "overhang", [5.0])[0]["overhang_mm"] == 5.0
    assert parameter_study(Specimen(), "friction", [0.3])[0]["friction"] == 0.3
    assert parameter_study(Specimen(), "n_layers", [8])[0]["n_layers"] == 8


def test_slipped_count_grows_with_deflection():
    spec = Specimen(n_layers=12)
    counts = [slipped_count(spec, w) for w in (1.0, 5.0, 6.0, 8.0, 50.0)]
    assert counts == sorted(counts) and counts[0] == 0 and counts[-1] == 11
