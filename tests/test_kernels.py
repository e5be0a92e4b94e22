"""Cubic spline kernel: normalisation, lattice sums, gradient (docs/methods.md §1)."""
import math

import numpy as np
import pytest

from sph.kernels import cubic_grad_factor, cubic_grad_factor_2d, cubic_w, cubic_w_2d


def naive_integral_3d(h, n=200):
    """∫W dV by the radial integral 4π∫W r² dr (midpoint rule)."""
    r = (np.arange(n) + 0.5) * h / n
    return sum(4 * math.pi * cubic_w(x, h) * x * x for x in r) * h / n


def test_kernel_integrates_to_one_3d():
    for h in (0.04, 0.1, 1.0):
        assert abs(naive_integral_3d(h, 2000) - 1.0) < 1e-3


def test_kernel_integrates_to_one_2d():
    h = 0.1
    n = 2000
    r = (np.arange(n) + 0.5) * h / n
    total = sum(2 * math.pi * cubic_w_2d(x, h) * x for x in r) * h / n
    assert abs(total - 1.0) < 1e-3


@pytest.mark.parametrize("d", [0.01, 0.04, 0.2])
def test_lattice_sum_is_one_over_volume(d):
    h = 2 * d
    g = np.arange(-3, 4) * d
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt(X ** 2 + Y ** 2 + Z ** 2).ravel()
    s = sum(cubic_w(x, h) for x in r)
    assert abs(s * d ** 3 - 1.0) < 0.02
    # with the particle on a lattice at spacing d: 26 neighbours strictly inside h (32 with |x| = h)
    assert sum(1 for x in r if 0 < x < h) == 26


def test_gradient_matches_finite_difference_and_is_antisymmetric():
    h = 0.1
    rng = np.random.default_rng(1)
    for _ in range(50):
        x = rng.uniform(-h, h, 3)
        r = np.linalg.norm(x)
        if r < 1e-3 or r > 0.99 * h:
            continue
        g = cubic_grad_factor(r, h) * x
        eps = 1e-7
        fd = np.array([(cubic_w(np.linalg.norm(x + eps * e), h) - cubic_w(np.linalg.norm(x - eps * e), h))
                       / (2 * eps) for e in np.eye(3)])
        assert np.allclose(g, fd, rtol=1e-5, atol=1e-3)
        g_neg = cubic_grad_factor(r, h) * (-x)
        assert np.array_equal(g_neg, -g)
    assert cubic_grad_factor(0.0, h) == 0.0
    assert cubic_grad_factor(1.01 * h, h) == 0.0 and cubic_w(1.01 * h, h) == 0.0


def test_gradient_2d_matches_finite_difference():
    h = 0.1
    for r in (0.01, 0.03, 0.05, 0.07, 0.09):
        eps = 1e-7
        fd = (cubic_w_2d(r + eps, h) - cubic_w_2d(r - eps, h)) / (2 * eps)
        assert abs(cubic_grad_factor_2d(r, h) * r - fd) < 1e-5 * abs(fd) + 1e-6


def test_fused_kernel_has_the_bits_of_the_branchy_pair():
    """The select-form (W, f) the neighbour list stores equals cubic_w / cubic_grad_factor to
    the last bit, at the branch points (0, 1e-9, h/2, h and their neighbours) and in between,
    also inside a vectorised loop over pairs (tests/test_neighbors checks the stored lists)."""
    from numba import njit

    from sph.kernels import cubic_w_and_grad_factor

    @njit
    def both(r, h, w, f):
        for k in range(r.shape[0]):              # the shape of the loop in write_pairs
            w[k], f[k] = cubic_w_and_grad_factor(r[k], h)

    rng = np.random.default_rng(3)
    for h in (0.0424, 0.1, 1.0):
        marks = np.array([0.0, 1e-9, 0.5 * h, h])
        near = np.concatenate([np.nextafter(marks, -1.0), marks, np.nextafter(marks, 2.0 * h)])
        r = np.concatenate([np.abs(near), rng.uniform(0.0, 1.1 * h, 20000), [2.0 * h]])
        w, f = np.empty_like(r), np.empty_like(r)
        both(r, h, w, f)
        assert np.array_equal(w, [cubic_w(x, h) for x in r])
        assert np.array_equal(f, [cubic_grad_factor(x, h) for x in r])
