"""The specimen description: validation names the parameter, presets match the paper."""

from __future__ import annotations

import dataclasses

import pytest

from analytic.specimen import PRESETS, Specimen, SpecimenError, preset


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"n_layers": 0}, "n_layers"),
        ({"n_layers": -3}, "n_layers"),
        ({"n_layers": 2.5}, "n_layers"),
        ({"n_layers": True}, "n_layers"),
        ({"thickness": -0.1}, "thickness"),
        ({"thickness": 0.0}, "thickness"),
        ({"width": 0.0}, "width"),
        ({"span": -1.0}, "span"),
        ({"overhang": -1.0}, "overhang"),
        ({"youngs_modulus": 0.0}, "youngs_modulus"),
        ({"poisson_ratio": 0.5}, "poisson_ratio"),
        ({"poisson_ratio": -0.1}, "poisson_ratio"),
        ({"friction": -0.2}, "friction"),
        ({"pressure": -0.01}, "pressure"),
        ({"pressure": float("nan")}, "pressure"),
        ({"span": float("inf")}, "span"),
        ({"thickness": "0.1"}, "thickness"),
    ],
)
def test_bad_parameter_is_named(changes, name):
    with pytest.raises(SpecimenError, match=name):
        Specimen(**changes)


def test_span_longer_than_stack_is_rejected():
    with pytest.raises(SpecimenError, match="span"):
        Specimen.from_total_length(total_length=90.0, span=100.0)


def test_total_length_of_the_paper():
    spec = Specimen.from_total_length(total_length=180.0, span=100.0)
    assert spec.overhang == pytest.approx(40.0)
    assert spec == Specimen()
    assert spec.total_length == pytest.approx(180.0)


def test_frozen_and_copy():
    spec = Specimen()
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.n_layers = 3  # type: ignore[misc]
    assert spec.with_(n_layers=8).n_layers == 8
    with pytest.raises(SpecimenError, match="n_layers"):
        spec.with_(n_layers=0)


def test_dict_round_trip_and_unknown_key():
    spec = Specimen(n_layers=12, pressure=0.048)
    assert Specimen.from_dict(spec.as_dict()) == spec
    with pytest.raises(SpecimenError, match="layers"):
        Specimen.from_dict({"layers": 3})


def test_plane_strain_modulus():
    spec = Specimen()
    assert spec.plane_strain_modulus == pytest.approx(1700.0 / (1 - 0.156**2))
    assert spec.slip_stress == pytest.approx(0.55 * 0.068)


def test_presets_cover_the_papers_studies():
    assert {PRESETS[f"paper-n{n}"].n_layers for n in (8, 12, 16, 20)} == {8, 12, 16, 20}
    assert [PRESETS[f"paper-n20-p{k}"].pressure for k in (24, 48, 68)] == [0.024, 0.048, 0.068]
    assert [PRESETS[f"paper-mu{m}"].friction for m in ("0.2", "0.3", "0.4", "0.5")] == [
        0.2,
        0.3,
        0.4,
        0.5,
    ]
    assert all(PRESETS[f"paper-mu{m}"].pressure == 0.070 for m in ("0.2", "0.5"))
    assert PRESETS["paper-Lh0"].overhang == 0.0 and PRESETS["paper-Lh40"].overhang == 40.0
    assert preset("paper-n8") == Specimen(n_layers=8)
    with pytest.raises(SpecimenError, match="unknown preset"):
        preset("paper-n9")
