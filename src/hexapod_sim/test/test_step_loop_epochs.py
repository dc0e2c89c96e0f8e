"""The sim's step loop and walk epochs: routes of another walk, stalls, the hazard memory."""

from __future__ import annotations

from hexapod_sim.execution.step_loop import STALL_WARN_S, StanceReport
from sim_terrains import flat_terrain, mined_terrain
from test_step_loop import Harness  # noqa: I100, I201 (the test folder's own module)


def test_a_waiting_walk_warns_what_it_waits_for_and_ends_as_a_stall():
    run = Harness(stall_timeout=20.0)
    run.start()
    assert run.loop.check_stall() == []
    run.clock.now_ns += int((STALL_WARN_S + 1) * 1e9)
    assert run.loop.check_stall() == []
    assert run.logged('warning', 'stance 0 has waited 6.0 s for a gait decision that answers '
                                 'stance 0')
    run.clock.now_ns += int(20e9)
    [report] = [p for p in run.loop.check_stall() if isinstance(p, StanceReport)]
    assert run.loop.finished.startswith('stall: no progress for 26 s')
    assert report.outcome.extras['walk_ended'] == run.loop.finished
    assert not report.outcome.executed and not report.new_stance
    # Progress (a step) restarts the count; an ended walk waits for nothing.
    assert run.loop.waits_for() == '' and run.loop.check_stall() == []


def test_progress_keeps_the_stall_count_at_zero():
    run = Harness(stall_timeout=5.0)
    run.start()
    for _ in range(5):
        run.clock.now_ns += int(4e9)
        run.walk(1)
        assert run.loop.check_stall() == [] and not run.loop.finished


def test_a_route_of_another_walk_epoch_is_never_followed():
    run = Harness(follow_route=True)
    run.start()
    start = run.loop.model.start
    route = [(start.x, start.y, 0.0, 1.0)]
    assert run.loop.set_route(route, epoch_ns=999) == []
    assert run.loop.follower is None and 'the route of walk epoch' in run.loop.waits_for()
    [report] = [p for p in run.loop.set_route(route, epoch_ns=1_000)
                if isinstance(p, StanceReport)]
    assert report.outcome.reason == 'reset: route segment 0' and run.loop.follower is not None


def test_the_interlock_of_a_rebuilt_walk_remembers_the_mines_a_later_map_lost():
    mined = mined_terrain([(1.2, 0.61, 0.04)])
    run = Harness(mined)
    run.start()
    remembered = run.loop.hazards.cells
    assert remembered > 0 and run.loop.backend.interlock.hazards is run.loop.hazards
    # A map of the same walk that says the mine is gone (say a bug let it through).
    run.source.terrain, run.source.new_walk = flat_terrain(), False
    run.loop.on_terrain(planner_up=False)
    assert run.loop.hazards.cells == remembered
    assert run.loop.backend.interlock.hazards.why_not(1.2, 0.61)
    # A new walk from the start pose forgets it.
    run.source.new_walk = True
    run.loop.on_terrain(planner_up=False)
    assert run.loop.hazards.cells == 0
