"""Pairing a stance's parts by stamp, and stances stamped ahead of the clock (issue 17)."""

from __future__ import annotations

from hexapod_planner.stance_sync import StanceSync

FEET = tuple((0.1 * leg, 0.0, 0.0) for leg in range(6))
BODY = (0.5, 1.0, 0.0)


def _send(sync: StanceSync, stamp: int, step: int, now: int | None = None, order=None):
    """Add the three parts of one stance; return what the last add returned."""
    values = {'feet': FEET, 'body': BODY, 'step': step}
    result = None
    for part in order or ('feet', 'body', 'step'):
        result = sync.add(part, stamp, values[part], now)
    return result


def test_a_stance_completes_when_its_three_parts_are_in_in_any_order():
    sync = StanceSync()
    assert sync.add('step', 10, 3) is None and sync.add('feet', 10, FEET) is None
    stance = sync.add('body', 10, BODY)
    assert (stance.step, stance.stamp_ns, stance.feet, stance.body) == (3, 10, FEET, BODY)
    assert _send(sync, 5, 2) is None  # older than one delivered


def test_a_stance_stamped_ahead_of_the_clock_waits_for_its_time():
    sync = StanceSync()
    assert _send(sync, 5_000, 7, now=1_000) is None
    assert sync.held.step == 7 and sync.tick(4_999) is None
    stance = sync.tick(5_000)
    assert stance.step == 7 and sync.tick(6_000) is None  # delivered once
    assert sync.last_stamp_ns == 5_000


def test_a_forged_stance_ahead_of_the_clock_loses_to_the_real_stance():
    # Issue 17: a stance stamped 4 s ahead with step 999, right after a reset, must not make
    # the consumer drop the real stances stamped in time.
    sync = StanceSync()
    assert _send(sync, 5_000_000_000, 999, now=1_000_000_000) is None
    real = _send(sync, 1_000_000_100, 0, now=1_000_000_200)
    assert real.step == 0 and sync.dropped.step == 999 and sync.held is None
    assert sync.tick(6_000_000_000) is None
    nxt = _send(sync, 1_100_000_000, 1, now=1_100_000_000)
    assert nxt.step == 1 and sync.dropped is None


def test_reset_forgets_the_held_stance():
    sync = StanceSync()
    _send(sync, 5_000, 7, now=1_000)
    sync.reset()
    assert sync.held is None and sync.tick(10_000) is None
    assert _send(sync, 2_000, 0, now=2_000).step == 0
