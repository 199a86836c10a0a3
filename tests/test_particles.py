"""The particle table (fortran/core/slick_particles.fypp): every field follows the particles
when they are reordered, removed or duplicated, the half-step fields with them."""

from __future__ import annotations

import numpy as np
import pytest

COUNTS = np.array([4, 3, 2], dtype=np.int32)   # two moving phases, one fixed
MOVING_PHASES = 2
MOVING = int(COUNTS[:MOVING_PHASES].sum())


def _column(probes, name: str) -> int:
    """The 0-based column of a real field in the probes' matrices."""
    first = int(probes.field_column(name))
    assert first > 0, name
    return first - 1


def _fields(probes, halves: bool) -> np.ndarray:
    """Every real field of every particle set to a value no other (field, particle) has;
    the half-step fields (the table's last columns) of the moving particles only."""
    columns = int(probes.field_columns())
    n = int(COUNTS.sum())
    values = 1000.0 * np.arange(1, columns + 1)[None, :] + np.arange(1, n + 1)[:, None]
    half = _column(probes, "vel_half")
    values[MOVING:, half:] = 0.0
    if not halves:
        values[:, half:] = 0.0
    return np.asfortranarray(values)


def _lay(probes, source, halves=True, permute=False):
    values = _fields(probes, halves)
    laid, labels = probes.field_remap(COUNTS, MOVING_PHASES, int(halves), int(permute),
                                      values, np.asarray(source, dtype=np.int32))
    return values, laid, labels[:, 0], labels[:, 1]


@pytest.mark.parametrize("halves", [True, False])
def test_a_remap_carries_every_field_of_its_sources(probes, halves):
    # Phase 1 loses its second particle and its fourth is split (named twice); phase 2
    # keeps all three in another order; the fixed phase loses one.
    source = [1, 3, 4, 4, 7, 5, 6, 8]
    values, laid, phase, ident = _lay(probes, source, halves)
    index = np.array(source) - 1
    moving = 4 + 3
    half = _column(probes, "vel_half")
    np.testing.assert_array_equal(laid[:, :half], values[index, :half])
    if halves:
        np.testing.assert_array_equal(laid[:moving, half:], values[index[:moving], half:])
        assert values[index[:moving], half:].all()
    assert not laid[moving:, half:].any()
    if not halves:
        assert not laid[:, half:].any()
    assert list(phase) == [1, 1, 1, 1, 2, 2, 2, 3]
    assert list(ident) == source        # a split's copy keeps the id until its caller renames it


def test_a_reorder_is_a_remap_by_the_inverse_rank(probes):
    rank = [3, 1, 4, 2, 6, 7, 5, 8, 9]       # each particle stays in its phase's range
    values, laid, phase, ident = _lay(probes, rank, permute=True)
    order = np.empty(len(rank), dtype=np.int32)
    order[np.array(rank) - 1] = np.arange(1, len(rank) + 1)
    _, remapped, remapped_phase, remapped_id = _lay(probes, order)
    np.testing.assert_array_equal(laid, remapped)
    np.testing.assert_array_equal(laid[:, _column(probes, "mass")],
                                  values[order - 1, _column(probes, "mass")])
    assert list(phase) == list(remapped_phase) == [1] * 4 + [2] * 3 + [3] * 2
    assert list(ident) == list(remapped_id) == list(order)


def test_the_table_has_the_fields_the_solver_steps():
    # A field the time loop reads but the table lacks would be left behind by a remap.
    from pyslick import _probes

    probes = _probes.slick_probes
    for name in ("pos", "vel", "density", "pressure", "smoothing_length", "mass",
                 "sound_speed", "vel_half", "density_half", "smoothing_length_half"):
        assert probes.field_column(name) > 0, name
    assert probes.field_column("no_such_field") == 0
