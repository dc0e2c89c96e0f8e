"""The numpy distance transform equals scipy's to the bit, on every shape and density."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from hexapod_terrain import distance


@pytest.fixture
def numpy_path(monkeypatch):
    """Force the numpy path, although this process has imported scipy.ndimage."""
    monkeypatch.setattr(distance, '_scipy_imported', lambda: False)
    monkeypatch.setattr(distance, 'NUMPY_WORK', 10 ** 18)


@settings(max_examples=300, deadline=None)
@given(rows=st.integers(1, 70), cols=st.integers(1, 70), seed=st.integers(0, 2 ** 32 - 1),
       density=st.sampled_from([0.0005, 0.01, 0.1, 0.5, 0.95]))
def test_the_transform_is_scipys_to_the_bit(rows, cols, seed, density):
    rng = np.random.default_rng(seed)
    zero = rng.random((rows, cols)) < density
    zero[rng.integers(rows), rng.integers(cols)] = True
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(distance, '_scipy_imported', lambda: False)
        patch.setattr(distance, 'NUMPY_WORK', 10 ** 18)
        ours = distance.distance_transform(zero)
    np.testing.assert_array_equal(ours, distance_transform_edt(~zero))


def test_a_map_of_the_project_size_and_one_lone_cell(numpy_path):
    rng = np.random.default_rng(3)
    zero = rng.random((150, 500)) < 0.01
    np.testing.assert_array_equal(distance.distance_transform(zero), distance_transform_edt(~zero))
    lone = np.zeros((40, 90), dtype=bool)
    lone[0, 89] = True  # the far corner: every distance crosses the whole map
    np.testing.assert_array_equal(distance.distance_transform(lone), distance_transform_edt(~lone))


def test_scipy_takes_over_once_imported_for_a_big_map_and_after_enough_work(monkeypatch):
    calls = []
    import scipy.ndimage

    monkeypatch.setattr(scipy.ndimage, 'distance_transform_edt',
                        lambda mask: calls.append(mask.shape) or np.zeros(mask.shape))
    monkeypatch.setattr(distance, '_scipy_imported', lambda: False)
    monkeypatch.setitem(distance._done, 'work', 0)
    monkeypatch.setattr(distance, 'NUMPY_WORK', 3 * 4 * 3 * 5)
    zero = np.ones((3, 4), dtype=bool)
    for _ in range(5):
        distance.distance_transform(zero)
    assert calls == []
    distance.distance_transform(zero)
    assert calls == [(3, 4)]
    monkeypatch.setitem(distance._done, 'work', 0)
    monkeypatch.setattr(distance, '_scipy_imported', lambda: True)
    distance.distance_transform(zero)
    assert calls == [(3, 4)] * 2
    monkeypatch.setattr(distance, '_scipy_imported', lambda: False)
    monkeypatch.setattr(distance, 'NUMPY_WORK', 10 ** 18)
    side = int(round(distance.BRUTE_LIMIT ** (1 / 3))) + 1
    distance.distance_transform(np.ones((side, side), dtype=bool))
    assert calls[-1] == (side, side)


def test_a_mask_with_nothing_to_measure_is_refused():
    with pytest.raises(ValueError, match='no cell'):
        distance.distance_transform(np.zeros((3, 3), dtype=bool))
