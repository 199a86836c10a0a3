"""The cell list finds exactly the pairs a brute-force search finds."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st


def cell_list_pairs(probes, x, y, support, mobile=None):
    n = len(x)
    mobile = n if mobile is None else mobile
    capacity = n * (n - 1) // 2 + 1
    count, first, second, column, bands = probes.neighbour_pairs(x, y, support, 0.0, mobile,
                                                                 capacity)
    first, second = first[:count], second[:count]
    # Race-free sums: a pair of moving particles lies in its first particle's band of
    # cells or the next one (slick_neighbours), and its band's pairs stand together.
    assert 1 <= column.min() and column.max() <= bands
    moving_pairs = second <= mobile
    step = column[second[moving_pairs] - 1] - column[first[moving_pairs] - 1]
    assert np.all((step == 0) | (step == 1))
    assert np.all(np.diff(column[first[moving_pairs] - 1]) >= 0)
    # A fixed particle is always second, and pairs with one come after all the others.
    assert np.all(first <= mobile)
    with_fixed = second > mobile
    assert not np.any(with_fixed[:-1] & ~with_fixed[1:])
    # Within each part, a particle's pairs stand together (the equations sum them in
    # registers): its index starts one run of `first` only.
    for part in (first[~with_fixed], first[with_fixed]):
        starts = part[np.r_[True, part[1:] != part[:-1]]] if part.size else part
        assert len(starts) == len(set(starts.tolist())), "a particle's pairs are split"
    pairs = set(zip(np.minimum(first, second).tolist(), np.maximum(first, second).tolist()))
    assert len(pairs) == count, "a pair was listed twice"
    return pairs


def brute_force_pairs(x, y, support, mobile=None):
    n = len(x)
    mobile = n if mobile is None else mobile
    found = set()
    for a in range(n):
        for b in range(a + 1, n):
            if a >= mobile and b >= mobile:
                continue
            reach = 0.5 * (support[a] + support[b])
            if (x[a] - x[b]) ** 2 + (y[a] - y[b]) ** 2 < reach**2:
                found.add((a + 1, b + 1))
    return found


def check(probes, x, y, support, mobile=None):
    x, y, support = (np.asarray(v, dtype=float) for v in (x, y, support))
    expected = brute_force_pairs(x, y, support, mobile)
    assert cell_list_pairs(probes, x, y, support, mobile) == expected
    return expected


def test_all_particles_in_one_cell(probes):
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 0.01, (2, 60))
    pairs = check(probes, x, y, np.full(60, 0.05))
    assert len(pairs) == 60 * 59 // 2


def test_particles_spread_over_many_cells(probes):
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-3, 5, 400), rng.uniform(0, 2, 400)
    pairs = check(probes, x, y, np.full(400, 0.3))
    assert len(pairs) > 100


def test_particles_on_cell_edges(probes):
    # A lattice whose spacing equals the support puts particles on cell faces and at
    # exactly the cut-off distance, which must not count (r < support).
    spacing = 0.25
    gx, gy = np.meshgrid(np.arange(8) * spacing, np.arange(6) * spacing)
    x, y = gx.ravel(), gy.ravel()
    assert check(probes, x, y, np.full(x.size, spacing)) == set()
    pairs = check(probes, x, y, np.full(x.size, spacing * (1 + 1e-9)))
    assert len(pairs) == 7 * 6 + 8 * 5


def test_variable_support_and_fixed_particles(probes):
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0, 1, (2, 300))
    support = rng.uniform(0.02, 0.15, 300)
    pairs = check(probes, x, y, support, mobile=120)
    assert all(a <= 120 for a, _ in pairs)


def test_far_outlier_keeps_grid_small(probes):
    rng = np.random.default_rng(4)
    x, y = rng.uniform(0, 1, (2, 200))
    x[0], y[0] = 1e6, -1e6
    check(probes, x, y, np.full(200, 0.1))


@given(st.integers(2, 120), st.floats(0.01, 2.0), st.integers(0, 2**31 - 1))
@settings(max_examples=40, deadline=None)
def test_random_clouds(probes, n, extent, seed):
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(0, extent, (2, n))
    support = rng.uniform(0.05, 0.3, n)
    check(probes, x, y, support, mobile=int(rng.integers(1, n + 1)))


def test_invalid_input_is_refused(probes):
    x = np.array([0.0, np.nan, 1.0])
    y = np.zeros(3)
    count, *_ = probes.neighbour_pairs(x, y, np.full(3, 0.1), 0.0, 3, 3)
    assert count == -1
    count, *_ = probes.neighbour_pairs(np.zeros(3), y, np.array([0.1, 0.0, 0.1]), 0.0, 3, 3)
    assert count == -1


def test_skin_widens_the_list(probes):
    rng = np.random.default_rng(6)
    x, y = rng.uniform(0, 1, (2, 300))
    support = np.full(300, 0.1)
    count, first, second, _, _ = probes.neighbour_pairs(x, y, support, 0.03, 300,
                                                        300 * 299 // 2)
    found = set(zip(np.minimum(first[:count], second[:count]).tolist(),
                    np.maximum(first[:count], second[:count]).tolist()))
    # reach = (0.1 + 0.1)/2 + 0.03 = 0.13
    assert found == brute_force_pairs(x, y, support + 0.03)
