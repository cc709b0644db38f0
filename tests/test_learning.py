"""The learning core: Eq. 1 / Eq. 2 objectives, the reference QP (PIQP) and the fast certified ADMM."""

from __future__ import annotations

import numpy as np
import pytest
from shared_qp_reference import solve_shared_qp

from placebot.learning import (
    LearningError,
    shared_objective,
    solve_shared_fast,
    svm_objective,
    train_independent,
    train_joint,
    train_svm,
)
from placebot.learning.regularizer import R_value, project_K, split_SB


def make_tasks(r=3, n=40, p=6, seed=0, noise=0.3):
    """Noisy linear rules sharing features 0 and 1; task-specific extras on features 2..."""
    rng = np.random.default_rng(seed)
    Xs, ys = [], []
    for i in range(r):
        w = np.zeros(p)
        w[0], w[1] = 1.0, -0.5
        w[2 + i % (p - 2)] += 0.7
        X = rng.normal(size=(n, p))
        ys.append(np.where(X @ w + 0.2 + noise * rng.normal(size=n) > 0, 1.0, -1.0))
        Xs.append(X)
    return Xs, ys


PARAMS = [(1.0, 0.0, 0.0), (1.0, 0.1, 0.3), (10.0, 0.5, 2.0), (0.1, 1.0, 1.0), (1.0, 5.0, 50.0), (3.0, 0.2, 0.05)]


@pytest.fixture(scope="module")
def tasks():
    return make_tasks()


@pytest.mark.parametrize("C,lam_s,lam_b", PARAMS)
def test_fast_matches_reference(tasks, C, lam_s, lam_b):
    Xs, ys = tasks
    ref = solve_shared_qp(Xs, ys, C, lam_s, lam_b)
    fast = solve_shared_fast(Xs, ys, C, lam_s, lam_b)
    assert ref.status == "solved" and fast.status == "solved"
    assert abs(fast.objective - ref.objective) <= 1e-4 * abs(ref.objective)
    # the certificate: small and consistent with the reference optimum
    assert fast.relative_gap <= 1e-4
    assert fast.dual_objective <= ref.objective * (1 + 1e-7) + 1e-9
    assert fast.dual_objective <= fast.objective
    # the reported objectives are Eq. 2 at the returned weights
    for res in (ref, fast):
        assert shared_objective(res.S, res.B, res.b, Xs, ys, C, lam_s, lam_b) == pytest.approx(res.objective, rel=1e-12)
    assert ref.duality_gap is not None and abs(ref.duality_gap) <= 1e-5 * max(1.0, abs(ref.objective))


def test_no_penalty_is_independent_svms(tasks):
    Xs, ys = tasks
    C = 2.0
    shared = solve_shared_fast(Xs, ys, C, 0.0, 0.0, tol=1e-7)
    ref = solve_shared_qp(Xs, ys, C, 0.0, 0.0)
    singles = [train_svm(X, y, C, tol=1e-7) for X, y in zip(Xs, ys)]
    total = sum(s.objective for s in singles)
    assert total == pytest.approx(ref.objective, rel=1e-5)
    assert shared.objective == pytest.approx(ref.objective, rel=1e-5)
    for s, X, y in zip(singles, Xs, ys):
        assert svm_objective(s.w, s.b, X, y, C) == pytest.approx(s.objective, rel=1e-12)
        assert s.relative_gap <= 1e-6
    ind = train_independent(Xs, ys, C)
    assert np.all(ind.B == 0.0)
    assert ind.objective == pytest.approx(ref.objective, rel=1e-4)


def test_joint_pools_tasks(tasks):
    Xs, ys = tasks
    j = train_joint(Xs, ys, 1.0)
    ref = solve_shared_qp([np.concatenate(Xs)], [np.concatenate(ys)], 1.0, 0.0, 0.0)
    assert j.objective == pytest.approx(ref.objective, rel=1e-4)
    assert j.decision(Xs[0]).shape == (len(ys[0]),)


def test_large_lam_b_shares_sparsity(tasks):
    Xs, ys = tasks
    # B only (S very expensive): each feature is used by every task or by none
    for solve in (solve_shared_qp, solve_shared_fast):
        res = solve(Xs, ys, 1.0, 100.0, 20.0)
        assert np.allclose(res.S, 0.0, atol=1e-6)
        nz = np.abs(res.W) > 1e-4
        assert np.all(nz.all(axis=0) | (~nz).all(axis=0)), nz
        assert 0 < nz.all(axis=0).sum() < Xs[0].shape[1]  # some features dropped together, some kept
    # an enormous lam_b switches everything off: W = 0
    res = solve_shared_fast(Xs, ys, 1.0, 100.0, 1e4)
    assert np.allclose(res.W, 0.0, atol=1e-8)


def test_regularizer_pieces():
    rng = np.random.default_rng(1)
    W = rng.normal(size=(5, 7))
    lam_s, lam_b = 0.3, 0.8
    S, B = split_SB(W, lam_s, lam_b)
    assert np.allclose(S + B, W)
    # the split is optimal: no random split of a column does better
    for _ in range(200):
        Bt = W * rng.uniform(0, 1, size=W.shape)
        v = lam_s * np.abs(W - Bt).sum() + lam_b * np.abs(Bt).max(axis=0).sum()
        assert v >= R_value(W, lam_s, lam_b) - 1e-12
    # projection onto K: feasible, and Fenchel equality R(w) = <w, v> at w = z - P(z), v = P(z)
    Z = 3 * rng.normal(size=(5, 7))
    V = project_K(Z, lam_s, lam_b)
    assert np.all(np.abs(V) <= lam_s + 1e-12) and np.all(np.abs(V).sum(axis=0) <= lam_b + 1e-9)
    Wp = Z - V
    assert R_value(Wp, lam_s, lam_b) == pytest.approx(float(np.sum(Wp * V)), rel=1e-9)


def test_bad_input_raises(tasks):
    Xs, ys = tasks
    with pytest.raises(LearningError, match="mismatched lengths"):
        solve_shared_fast(Xs, ys[:2], 1.0, 0.1, 0.1)
    with pytest.raises(LearningError, match="mismatched lengths"):
        solve_shared_qp([Xs[0]], [ys[0][:-1]], 1.0, 0.1, 0.1)
    bad = [y.copy() for y in ys]
    bad[1][3] = 0.0
    with pytest.raises(LearningError, match=r"task 1: labels must be -1 or \+1"):
        solve_shared_fast(Xs, bad, 1.0, 0.1, 0.1)
    nan = [X.copy() for X in Xs]
    nan[2][5, 1] = np.nan
    with pytest.raises(LearningError, match="task 2: NaN"):
        solve_shared_qp(nan, ys, 1.0, 0.1, 0.1)
    with pytest.raises(LearningError, match="C must be positive"):
        solve_shared_fast(Xs, ys, -1.0, 0.1, 0.1)
    with pytest.raises(LearningError, match="lam_b must be non-negative"):
        shared_objective(np.zeros((3, 6)), np.zeros((3, 6)), np.zeros(3), Xs, ys, 1.0, 0.1, -0.1)
    with pytest.raises(LearningError, match="features"):
        solve_shared_fast([Xs[0], Xs[1][:, :5]], ys[:2], 1.0, 0.1, 0.1)
    with pytest.raises(LearningError, match=r"S must have shape \(3, 6\)"):
        shared_objective(np.zeros((2, 6)), np.zeros((3, 6)), np.zeros(3), Xs, ys, 1.0, 0.1, 0.1)
    with pytest.raises(LearningError, match="C must be positive"):
        svm_objective(np.zeros(6), 0.0, Xs[0], ys[0], 0.0)


def test_strict_raises_when_not_converged(tasks):
    Xs, ys = tasks
    with pytest.raises(LearningError, match="did not reach"):
        solve_shared_fast(Xs, ys, 100.0, 0.1, 0.1, max_iter=20, strict=True)
    res = solve_shared_fast(Xs, ys, 100.0, 0.1, 0.1, max_iter=20)
    assert res.status == "max_iter" and res.relative_gap > 0
