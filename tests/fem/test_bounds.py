"""What an FE run can resolve and afford (fem.bounds): penalties, rollers, steps."""

from __future__ import annotations

import pytest

from analytic.specimen import Specimen
from fem import bounds
from fem.bounds import check_penalties, check_steps, check_support_resolved, fewest_steps
from fem.settings import PathSettings, SettingsError, SolverSettings
from fem.supports import SupportError, support_of
from meshes.resolution import Resolution

PAPER = Specimen()


def test_the_fewest_steps_count_the_ramp_and_the_largest_increment():
    # 0.05, 0.1, 0.2, 0.4 (0.75 mm), then 0.5 mm steps: 14.5 -> 15 more
    assert fewest_steps(8.0, 0.05, 0.5, 2.0) == 19
    assert fewest_steps(8.0, 0.5, 0.5, 2.0) == 16
    assert fewest_steps(8.0, 1e-5, 0.5, 1.0) == bounds.MAX_STEPS + 1  # cannot grow: 800k
    assert fewest_steps(8.0, 0.05, 1e-5, 2.0) == bounds.MAX_STEPS + 1


def test_a_run_beyond_the_step_bound_is_refused_with_the_figure():
    path = PathSettings(max_increment=1e-5, min_increment=1e-6)
    with pytest.raises(SettingsError, match=r"--max-increment: .* at least 8e\+05 steps"):
        check_steps(8.0, path, {"max_increment": "--max-increment"})
    assert check_steps(8.0, PathSettings(), {"max_increment": "--max-increment"}) == 19
    fine = 8.0 / bounds.MAX_STEPS  # the bound itself is allowed
    check_steps(
        8.0, PathSettings(max_increment=fine, initial_increment=fine), {"max_increment": ""}
    )


def test_penalties_are_scaled_by_the_specimen():
    ok = SolverSettings()
    check_penalties(ok, PAPER)  # k_N h / E = 59
    stiff = ok.with_(k_normal=bounds.MAX_PENALTY_RATIO * PAPER.youngs_modulus / PAPER.thickness)
    check_penalties(stiff, PAPER)  # the bound itself
    with pytest.raises(SettingsError, match=r"--k-normal: k h / E = 1\.1e\+05"):
        check_penalties(stiff.with_(k_normal=stiff.contact.k_normal * 1.1), PAPER)
    with pytest.raises(SettingsError, match="--k-normal: the vacuum's interpenetration"):
        check_penalties(ok.with_(k_normal=10.0), PAPER)
    with pytest.raises(SettingsError, match="--k-tangent: the elastic slip"):
        check_penalties(ok.with_(k_tangent=1.0), PAPER)
    check_penalties(ok.with_(k_normal=10.0, k_tangent=1.0), PAPER.with_(pressure=0.0))


def test_a_roller_the_nodes_cannot_resolve_is_refused_with_the_length_it_needs():
    """R >= s^2 / (8 MAX_SINK h): nodes s = 0.125 mm apart (Q2, 0.25 mm elements at the
    support) on 0.1 mm sheets need R >= 0.195 mm; a 1e-3 mm roller needs 0.0179 mm elements."""
    mesh = Resolution()
    check_support_resolved(support_of("roller", 0.196), PAPER, mesh)
    with pytest.raises(SupportError, match=r"--roller-radius 0\.19 mm .* <= 0\.247 mm .*>= 0\.195"):
        check_support_resolved(support_of("roller", 0.19), PAPER, mesh)
    with pytest.raises(SupportError, match=r"element length <= 0\.0179 mm"):
        check_support_resolved(support_of("roller", 1e-3), PAPER, mesh)
    fine = Resolution(refined_length=0.015)
    check_support_resolved(support_of("roller", 1e-3), PAPER, fine)  # resolved by a finer mesh
    for radius in (50.0, 1000.0, 1e308):
        with pytest.raises(SupportError, match=r"--roller-radius must be < L/2 = 50 mm"):
            check_support_resolved(support_of("roller", radius), PAPER, mesh)
    with pytest.raises(SupportError, match="--nose-radius"):
        check_support_resolved(support_of("roller", nose_radius=1e-4), PAPER, mesh)
    check_support_resolved(support_of("point"), PAPER, mesh)  # nothing to resolve


def test_the_quadrature_degree_is_bounded():
    assert SolverSettings(quadrature_degree=8).quadrature_degree == 8
    with pytest.raises(SettingsError, match="quadrature_degree must be <= 8"):
        SolverSettings(quadrature_degree=1000)  # 469 GiB
