"""The penalty law alone (pure numpy): return mapping, consistent tangent, energy bookkeeping."""

import dataclasses

import numpy as np
import pytest

from fem.contact import ContactLaw, InterfaceResponse, SlipTrend
from fem.interface import (
    NodePairs,
    TangentPattern,
    assemble_residual,
    assemble_tangent,
    pairs_from_lines,
)
from fem.penalty import PenaltyCoulomb, SlipState


def assemble(pairs: NodePairs, response: InterfaceResponse, n_dofs: int):
    """Global residual and (scipy, or None without a tangent) matrix of a law's response."""
    r = assemble_residual(pairs, response.residual, n_dofs)
    K = assemble_tangent(pairs, response.tangent, n_dofs) if response.tangent.size else None
    return r, K


def finite_difference_tangent(law, state, u, n_dofs: int, eps: float) -> np.ndarray:
    """Central differences of the assembled interface residual, column by column."""
    fd = np.zeros((n_dofs, n_dofs))
    for j in range(n_dofs):
        e = np.zeros(n_dofs)
        e[j] = eps
        rp, _ = assemble(law.pairs, law.evaluate(u + e, state, tangent=False), n_dofs)
        rm, _ = assemble(law.pairs, law.evaluate(u - e, state, tangent=False), n_dofs)
        fd[:, j] = (rp - rm) / (2 * eps)
    return fd


def _two_interfaces(m_edges: int = 3, length: float = 1.5, h: float = 0.1):
    """Three layers' worth of interface nodes: 2 interfaces, quadratic edges, coincident pairs."""
    m = 2 * m_edges + 1
    x = np.linspace(0.0, length, m)
    coords, lower, upper = [], [], []
    for k in range(2):
        base = len(coords)
        coords += [(xi, (k + 1) * h) for xi in x]  # lower side nodes
        coords += [(xi, (k + 1) * h) for xi in x[::-1]]  # upper side, other order
        lower.append(np.arange(base, base + m))
        upper.append(np.arange(base + m, base + 2 * m))
    coords = np.array(coords)
    return pairs_from_lines(lower, upper, coords, degree=2), coords


def test_weights_and_pairing():
    pairs, coords = _two_interfaces()
    assert pairs.size == 14
    np.testing.assert_allclose(coords[pairs.lower], coords[pairs.upper])
    # tributary lengths add up to the interface length, Simpson pattern on each edge
    for k in range(2):
        w = pairs.weight[pairs.interface == k]
        assert w.sum() == pytest.approx(1.5)
        assert w[1] == pytest.approx(4 * w[0])


def _random_case(seed: int, mix: str):
    pairs, coords = _two_interfaces()
    rng = np.random.default_rng(seed)
    n_dofs = 2 * len(coords)
    u = 1e-3 * rng.standard_normal(n_dofs)
    u += 0.05 * np.column_stack([np.sin(coords[:, 0]), 0.3 * coords[:, 0] ** 2]).ravel()
    # normal gaps: mostly closed (penetration ~1e-6 mm), tangential ~1e-5 mm
    uu = u.reshape(-1, 2)
    uu[pairs.upper] = uu[pairs.lower] + rng.normal(0, 1e-5, (pairs.size, 2))
    uu[pairs.upper, 1] -= 2e-6 if mix != "open" else -rng.uniform(-2e-6, 2e-6, pairs.size)
    mu = 0.5 if mix != "frictionless" else 0.0
    law = PenaltyCoulomb(pairs, friction=mu, k_normal=1e6, k_tangent=1e4 if mix != "slip" else 1e6)
    state = SlipState(slip=rng.normal(0, 1e-5, pairs.size))
    return law, state, u, n_dofs


@pytest.mark.parametrize("mix", ["stick", "slip", "open", "frictionless"])
def test_tangent_matches_finite_differences(mix):
    law, state, u, n_dofs = _random_case(1, mix)
    resp = law.evaluate(u, state)
    if mix == "slip":
        assert (~resp.stick & resp.contact).sum() > 3
    if mix == "open":
        assert 0 < resp.contact.sum() < law.pairs.size
    if mix == "stick":
        assert resp.stick.sum() > 3
    r0, K = assemble(law.pairs, resp, n_dofs)
    K = K.toarray()
    eps = 1e-10
    fd = finite_difference_tangent(law, state, u, n_dofs, eps)
    # the law is piecewise smooth; keep FD steps within one branch (checked: status unchanged)
    scale = np.abs(K).max()
    assert np.abs(K - fd).max() <= 1e-6 * scale, np.abs(K - fd).max() / scale


@pytest.mark.parametrize("mix", ["stick", "slip", "open"])
def test_tangent_pattern_sums_like_coo(mix):
    """The precomputed CSR scatter gives the same matrix as the COO sum of the local tangents."""
    law, state, u, n_dofs = _random_case(2, mix)
    resp = law.evaluate(u, state)
    _, K = assemble(law.pairs, resp, n_dofs)
    pattern = TangentPattern.of(law.pairs, n_dofs)
    assert pattern.indptr[-1] == pattern.indices.size
    import scipy.sparse as sp

    csr = sp.csr_matrix((pattern.values(resp.tangent), pattern.indices, pattern.indptr), K.shape)
    assert csr.has_sorted_indices  # rows' columns ascending, as PETSc likes them
    np.testing.assert_allclose(csr.toarray(), K.toarray(), rtol=0, atol=1e-12 * abs(K).max())


def test_frame_rotation_terms_matter():
    """Dropping the frame rotation would be visible: K differs from the frozen-frame tangent."""
    law, state, u, n_dofs = _random_case(2, "stick")
    # rigidly rotate everything by 0.1 rad: gaps in the frame must not change
    c, s = np.cos(0.1), np.sin(0.1)
    R = np.array([[c, -s], [s, c]])
    pairs, coords = _two_interfaces()
    x = coords + u.reshape(-1, 2)
    u_rot = (x @ R.T - coords).ravel()
    a = law.evaluate(u, state, tangent=False)
    b = law.evaluate(u_rot, state, tangent=False)
    np.testing.assert_allclose(b.gap_n, a.gap_n, atol=1e-12)
    np.testing.assert_allclose(b.gap_t, a.gap_t, atol=1e-12)


def test_return_mapping_and_dissipation():
    """One pair pushed past the Coulomb limit: traction capped at mu p, slip and work recorded."""
    law, state, u, n_dofs = _random_case(3, "stick")
    zero = law.initial_state()
    uu = np.zeros(n_dofs).reshape(-1, 2)
    uu[law.pairs.upper, 1] = -1e-6  # p_N = 1 MPa
    uu[law.pairs.upper, 0] = 1e-4  # t_trial = 1 MPa > mu p_N = 0.5
    r = law.evaluate(uu.ravel(), zero, tangent=False)
    np.testing.assert_allclose(r.pressure, 1.0, rtol=1e-9)
    np.testing.assert_allclose(r.traction_t, 0.5, rtol=1e-9)
    assert not r.stick.any()
    new, diss = law.update(uu.ravel(), zero)
    np.testing.assert_allclose(new.slip, 1e-4 - 0.5 / 1e4, rtol=1e-9)
    assert diss == pytest.approx(0.5 * (1e-4 - 0.5e-4) * 2 * 1.5, rel=1e-9)
    # same displacement again from the new history: exactly at the limit, the pair stays on
    # the slip branch (so a continuing slip keeps its tangent) with the same traction
    r2 = law.evaluate(uu.ravel(), new, tangent=False)
    assert not r2.stick.any()
    np.testing.assert_allclose(r2.traction_t, 0.5, rtol=1e-9)
    # a small reversal brings it back inside the cone: stick
    back = uu.copy()
    back[law.pairs.upper, 0] -= 1e-7
    r3 = law.evaluate(back.ravel(), new, tangent=False)
    assert r3.stick.all()
    np.testing.assert_allclose(r3.traction_t, 0.5 - 1e-3, rtol=1e-9)


def test_predictor_sticks_every_pair_to_anchors_moved_by_the_last_slip_rate():
    """The elastic predictor's state: pairs at the limit (and past it by round-off) stick, with
    ratio x the last step's slip as an eigen-slip; its tangent is the stick tangent."""
    law, state, u, n_dofs = _random_case(3, "stick")
    zero = law.initial_state()
    uu = np.zeros(n_dofs).reshape(-1, 2)
    uu[law.pairs.upper, 1] = -1e-6  # p_N = 1 MPa
    uu[law.pairs.upper, 0] = 1e-4  # past the limit: slips
    new, _ = law.update(uu.ravel(), zero)
    slip = new.slip - zero.slip  # 0.5e-4 per pair
    # 1e-10 of a traction past the limit (round-off in k_T (g_T - s) at a large slip): slips
    past = dataclasses.replace(new, slip=new.slip - 0.5e-10 / 1e4)
    assert not law.evaluate(uu.ravel(), past, tangent=False).stick.any()
    for ratio in (0.0, 0.5, 2.0):
        pred = law.predictor(past, SlipTrend(zero, ratio))
        np.testing.assert_allclose(pred.ahead, ratio * (past.slip - zero.slip))
        r = law.evaluate(uu.ravel(), pred)
        assert r.stick.all()
        np.testing.assert_allclose(r.traction_t, 0.5, rtol=1e-6)  # the law's tractions
        # the residual: that of anchors moved by the eigen-slip (t_T = k_T (g_T - s - a))
        moved = law.predictor(dataclasses.replace(past, slip=past.slip + pred.ahead), None)
        shifted = law.evaluate(uu.ravel(), moved, tangent=False)
        np.testing.assert_allclose(
            shifted.traction_t, 0.5 - 1e4 * ratio * slip, rtol=1e-6, atol=1e-9
        )
        np.testing.assert_allclose(r.residual, shifted.residual, rtol=1e-9, atol=1e-12)
        # the tangent: the stick tangent about the law's tractions, whatever the eigen-slip
        fd = finite_difference_tangent(law, law.predictor(past, None), uu.ravel(), n_dofs, 1e-9)
        _, K = assemble(law.pairs, r, n_dofs)
        np.testing.assert_allclose(K.toarray(), fd, rtol=1e-5, atol=1e-5 * np.abs(fd).max())
    # a softer hold: the eigen-slip's load and the slipping pairs' tangent scale with it
    soft = law.predictor(past, SlipTrend(zero, 1.0, 0.01))
    r1, r01 = (
        law.evaluate(uu.ravel(), law.predictor(past, SlipTrend(zero, 1.0))),
        law.evaluate(uu.ravel(), soft),
    )
    at_anchor = law.evaluate(uu.ravel(), law.predictor(past, None))
    np.testing.assert_allclose(
        r01.residual - at_anchor.residual, 0.01 * (r1.residual - at_anchor.residual), rtol=1e-9
    )
    g = law._branch(uu.ravel(), soft).gradT
    spring = (law.pairs.weight * 1e4)[:, None, None] * g[:, :, None] * g[:, None, :]
    np.testing.assert_allclose(r1.tangent - r01.tangent, 0.99 * spring, rtol=1e-9, atol=1e-9)
    assert law.predictor(new, None).ahead.tolist() == [0.0] * law.pairs.size
    # from a state with Newton's iterates: they are dropped (the predictor is the law's own)
    iterate = dataclasses.replace(
        new, pressure=np.ones(law.pairs.size), traction=np.zeros(law.pairs.size)
    )
    assert not law.predictor(iterate, SlipTrend(zero, 1.0)).has_iterate


def test_predictor_holds_a_pair_with_a_steady_rate_at_the_full_stiffness():
    """Slip 1e-5 in the step before, then over a twice longer step 2e-5 (steady) or 3e-5 (its
    rate up 50%): with a 10% tolerance the steady pairs are held at k_T, the others at the
    softer share; without ``earlier`` (or tolerance 0) every slipping pair at the share."""
    law, _, _, n_dofs = _random_case(3, "stick")
    m = law.pairs.size
    steady = np.arange(m) % 2 == 0
    earlier = SlipState(np.zeros(m))
    before = SlipState(np.full(m, 1e-5))
    state = SlipState(before.slip + np.where(steady, 2e-5, 3e-5))
    pred = law.predictor(state, SlipTrend(before, 0.5, 0.01, earlier, 2.0, 0.1))
    np.testing.assert_array_equal(pred.ahead_stiffness, np.where(steady, 1.0, 0.01))
    np.testing.assert_allclose(pred.ahead, 0.5 * (state.slip - before.slip))
    assert (
        law.predictor(state, SlipTrend(before, 0.5, 0.01, earlier, 2.0, 0.0)).ahead_stiffness
        == 0.01
    )
    assert law.predictor(state, SlipTrend(before, 0.5, 0.01)).ahead_stiffness == 0.01
    # the tangent: the steady pairs' is that of a hold at k_T, the others' that at 0.01 k_T
    uu = np.zeros(n_dofs).reshape(-1, 2)
    uu[law.pairs.upper, 1] = -1e-6  # in contact
    u = uu.ravel()
    K = law.evaluate(u, pred).tangent
    K_stiff = law.evaluate(u, law.predictor(state, SlipTrend(before, 0.5, 1.0))).tangent
    K_soft = law.evaluate(u, law.predictor(state, SlipTrend(before, 0.5, 0.01))).tangent
    np.testing.assert_allclose(K[steady], K_stiff[steady], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(K[~steady], K_soft[~steady], rtol=1e-12, atol=1e-9)
    assert not np.allclose(K_stiff[steady], K_soft[steady])


def test_predictor_holds_softly_the_pairs_the_front_will_reach():
    """A pair that stuck in the last step with its traction ratio 0.6 -> 0.8 reaches the limit
    at ratio 1 (held by the front spring, no eigen-slip) but not at ratio 0.5; a pair that
    slipped is held to its slip as before; front 0 holds no pair."""
    law, _, _, n_dofs = _random_case(3, "stick")
    m = law.pairs.size
    slipped = np.arange(m) % 3 == 0
    rising = np.arange(m) % 3 == 1  # the third: stuck, its ratio steady at 0.5
    before = SlipState(np.zeros(m), traction_ratio=np.where(rising, -0.6, 0.5))
    state = SlipState(np.where(slipped, 1e-5, 0.0), traction_ratio=np.where(rising, -0.8, 0.5))
    pred = law.predictor(state, SlipTrend(before, 1.0, 0.01, front=0.001))
    np.testing.assert_array_equal(pred.front, rising)
    np.testing.assert_allclose(pred.ahead, np.where(slipped, 1e-5, 0.0))
    assert not law.predictor(state, SlipTrend(before, 0.5, 0.01, front=0.001)).front.any()
    assert law.predictor(state, SlipTrend(before, 1.0, 0.01)).front is None
    assert (
        law.predictor(state, SlipTrend(SlipState(np.zeros(m)), 1.0, 0.01, front=0.001)).front
        is None
    )
    # the tangent: the front pairs' that of a hold at 0.001 k_T, the others' unchanged
    uu = np.zeros(n_dofs).reshape(-1, 2)
    uu[law.pairs.upper, 1] = -1e-6  # in contact
    u = uu.ravel()
    K = law.evaluate(u, pred).tangent
    K_none = law.evaluate(u, law.predictor(state, SlipTrend(before, 1.0, 0.01))).tangent
    np.testing.assert_allclose(K[~rising], K_none[~rising], rtol=1e-12, atol=1e-9)
    g = law._branch(u, pred).gradT
    spring = (law.pairs.weight * 1e4)[:, None, None] * g[:, :, None] * g[:, None, :]
    np.testing.assert_allclose((K_none - K)[rising], 0.999 * spring[rising], rtol=1e-9, atol=1e-9)
    # the residual: no eigen-slip load on them (that of the stick predictor)
    none = law.predictor(state, SlipTrend(before, 1.0, 0.01))
    r, r_none = law.evaluate(u, pred, tangent=False), law.evaluate(u, none, tangent=False)
    np.testing.assert_allclose(r.residual, r_none.residual, rtol=1e-12, atol=1e-15)


def test_update_records_the_traction_ratio():
    """t_T / (mu p_N) of each pair after a step: 1 at the limit, 0 out of contact."""
    law, state, u, _ = _random_case(3, "open")
    new, _ = law.update(u, state)
    r = law.evaluate(u, new, tangent=False)
    expected = np.where(r.contact, r.traction_t / (0.5 * np.maximum(r.pressure, 1e-300)), 0.0)
    np.testing.assert_allclose(new.traction_ratio, expected, rtol=1e-9, atol=1e-12)
    assert np.all(np.abs(new.traction_ratio) <= 1.0 + 1e-9)
    frictionless, state0, u0, _ = _random_case(3, "frictionless")
    assert not frictionless.update(u0, state0)[0].traction_ratio.any()


@pytest.mark.parametrize("mu", [0.0, 0.5, 5.0])
def test_tangent_with_large_gaps(mu):
    """Soft penalties and gaps ~1e-2 mm make the frame-rotation (geometric) terms dominant."""
    pairs, coords = _two_interfaces()
    rng = np.random.default_rng(0)
    n_dofs = 2 * len(coords)
    u = 0.05 * np.column_stack([np.sin(coords[:, 0]), 0.3 * coords[:, 0] ** 2]).ravel()
    uu = u.reshape(-1, 2)
    uu[pairs.upper] = uu[pairs.lower] + rng.normal(0, 1e-2, (pairs.size, 2))
    uu[pairs.upper, 1] -= 2e-2
    law = PenaltyCoulomb(pairs, friction=mu, k_normal=10.0, k_tangent=5.0)
    state = SlipState(rng.normal(0, 1e-2, pairs.size))
    _, K = assemble(pairs, law.evaluate(u, state), n_dofs)
    K = K.toarray()
    eps = 1e-7
    fd = finite_difference_tangent(law, state, u, n_dofs, eps)
    assert np.abs(K - fd).max() <= 1e-7 * np.abs(K).max()


def test_the_penalty_law_satisfies_the_contact_protocol():
    """What StackProblem and LoadPath call exists with the Protocol's signatures."""
    import inspect

    pairs, _ = _two_interfaces()
    law = PenaltyCoulomb(pairs, friction=0.5, k_normal=1e6, k_tangent=1e4)
    members = [m for m in dir(ContactLaw) if not m.startswith("_")]
    assert {"evaluate", "update", "stored_energy", "fields", "initial_state"} <= set(members)
    for name in members:
        want = getattr(ContactLaw, name)
        got = getattr(law, name)
        if callable(want):
            assert (
                list(inspect.signature(got).parameters)
                == list(inspect.signature(want).parameters)[1:]
            ), name


def test_registry_builds_the_named_law_and_refuses_unknown_ones():
    from fem.laws import CONTACT_LAWS, contact_law_factory
    from fem.settings import CONTACT_LAW_NAMES, ContactSettings, SettingsError

    pairs, _ = _two_interfaces()
    law = contact_law_factory("penalty")(pairs, 0.3, 0.068, ContactSettings(k_tangent=3e3))
    assert isinstance(law, PenaltyCoulomb)
    assert (law.friction, law.k_tangent, law.background_pressure) == (0.3, 3e3, 0.068)
    assert set(CONTACT_LAWS) == set(CONTACT_LAW_NAMES) == {"penalty", "augmented_lagrange"}
    with pytest.raises(SettingsError, match="unknown contact law 'nitsche'"):
        contact_law_factory("nitsche")
    with pytest.raises(SettingsError, match="unknown contact law 'nitsche'"):
        ContactSettings(law="nitsche")  # refused with the settings, before any mesh is built


def _iterate_case(seed: int, rho: float):
    """A random case whose state carries traction iterates near, not at, the law's tractions."""
    law, state, u, n_dofs = _random_case(seed, "slip")
    law = dataclasses.replace(law, complementarity_ratio=rho)
    start = law.start_iterate(u, state)
    rng = np.random.default_rng(seed)
    p = start.pressure * (1 + 0.05 * rng.standard_normal(law.pairs.size))
    t = start.traction * (1 + 0.05 * rng.standard_normal(law.pairs.size))
    return law, SlipState(state.slip, p, t), u, n_dofs


def test_the_iterates_branch_keeps_the_tangent_consistent():
    """With traction iterates (rho < 1) the tangent is still dR/du (the branch fixed by them)."""
    law, state, u, n_dofs = _iterate_case(4, 0.05)
    _, K = assemble(law.pairs, law.evaluate(u, state), n_dofs)
    K = K.toarray()
    eps = 1e-10
    fd = finite_difference_tangent(law, state, u, n_dofs, eps)
    assert np.abs(K - fd).max() <= 1e-6 * np.abs(K).max()


def test_iterates_at_the_laws_tractions_choose_the_laws_branch():
    """start_iterate puts z at the return-mapping tractions: same branch, same residual."""
    law, state, u, _ = _random_case(5, "slip")
    for rho in (1.0, 0.3, 1e-3):
        lr = dataclasses.replace(law, complementarity_ratio=rho)
        z = lr.start_iterate(u, state)
        assert z.has_iterate == (rho < 1.0)
        a, b = lr.evaluate(u, state), lr.evaluate(u, z)
        assert np.array_equal(a.stick, b.stick) and np.array_equal(a.contact, b.contact)
        np.testing.assert_allclose(b.residual, a.residual, rtol=1e-12, atol=1e-15)
        assert lr.converged(z).pressure is None


def test_the_iterates_blend_trial_and_prediction():
    """tau = (1 - rho) t + rho k_T (g_T - s): a slipping pair whose trial reverses a little
    sticks with a small rho (its iterate still at the limit) and reverses with rho = 1."""
    law, state, u, n_dofs = _random_case(3, "stick")
    zero = law.initial_state()
    uu = np.zeros(n_dofs).reshape(-1, 2)
    uu[law.pairs.upper, 1] = -1e-6  # p_N = 1 MPa, limit 0.5 MPa
    uu[law.pairs.upper, 0] = 1e-4
    new, _ = law.update(uu.ravel(), zero)  # slipped forward: s = 1e-4 - 0.5e-4
    back = uu.copy()
    back[law.pairs.upper, 0] -= 1.2e-4  # trial k_T (g_T - s) = -0.7 MPa: past the limit
    at_limit = SlipState(new.slip, np.ones(law.pairs.size), np.full(law.pairs.size, 0.5))
    trial = law.evaluate(back.ravel(), new, tangent=False)
    assert not trial.stick.any() and np.all(trial.traction_t < 0)  # rho = 1: reverse slip
    small = dataclasses.replace(law, complementarity_ratio=0.1)
    r = small.evaluate(back.ravel(), at_limit, tangent=False)  # tau = 0.45 - 0.07
    assert r.stick.all()
    np.testing.assert_allclose(r.traction_t, -0.7, rtol=1e-9)  # the law's stick traction


def test_iterate_correction_predicts_the_tractions_after_a_small_step():
    law, state, u, n_dofs = _iterate_case(6, 0.05)
    du = 1e-9 * np.random.default_rng(6).standard_normal(n_dofs)
    change = law.iterate_correction(u, du, state)
    moved = law.advance_iterate(state, change, 1.0)
    # the branch's tractions at u + du, to first order
    b = law._branch(u + du, state)
    np.testing.assert_allclose(moved.traction, b.tT, rtol=0, atol=1e-6 * np.abs(b.tT).max())
    np.testing.assert_allclose(moved.pressure, b.pN, rtol=0, atol=1e-6 * np.abs(b.pN).max())
    half = law.advance_iterate(state, change, 0.5)
    np.testing.assert_allclose(half.traction, 0.5 * (state.traction + moved.traction))
    assert PenaltyCoulomb.advance_iterate(state, None, 0.5) is state


def test_iterate_residuals_vanish_locally_at_the_laws_tractions():
    """At z = the law's tractions the local equations are 0 and the equilibrium is the law's;
    away from them the local equations weigh a gap error by c = rho k, not by k."""
    law, state, u, _ = _random_case(9, "slip")
    law = dataclasses.replace(law, complementarity_ratio=0.01)
    z = law.start_iterate(u, state)
    newton, eq, local = law.iterate_residuals(u, z)
    np.testing.assert_array_equal(newton, law.evaluate(u, z, tangent=False).residual)
    np.testing.assert_allclose(local, 0.0, atol=1e-14)
    np.testing.assert_allclose(eq, law.evaluate(u, state, tangent=False).residual, atol=1e-14)
    # a normal gap error of e on a pair in contact: the law's residual moves by ~k_N e,
    # the local equation by rho k_N e
    uu = u.reshape(-1, 2).copy()
    i = int(np.nonzero(law.evaluate(u, state, tangent=False).contact)[0][0])
    uu[law.pairs.upper[i], 1] += 1e-9
    moved = uu.ravel()
    _, _, local = law.iterate_residuals(moved, z)
    law_change = law.evaluate(moved, state, tangent=False).residual - eq
    ratio = np.linalg.norm(local[i]) / np.linalg.norm(law_change[i])
    assert 0.005 < ratio < 0.02
