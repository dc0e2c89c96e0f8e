"""``python -m hexapod_planner.jit`` warms the kernels once, then trusts its stamp."""

from __future__ import annotations

import os

import pytest

from hexapod_planner import jit, stance_kernel


def test_the_warm_up_runs_once_per_stamp_and_again_for_new_sources(tmp_path, monkeypatch):
    pytest.importorskip('numba')
    monkeypatch.setenv('NUMBA_CACHE_DIR', str(tmp_path))
    monkeypatch.setattr(jit, 'enabled', lambda: True)
    calls = []
    monkeypatch.setattr(stance_kernel, 'warm_up', lambda: calls.append(1) or 0.0)
    assert jit.main([]) == 0 and jit.main([]) == 0
    assert len(calls) == 1
    stamp = jit.ready_stamp()
    assert stamp.parent == tmp_path and stamp.exists()
    # A kernel source of another size or time (an edit, a checkout) names another stamp.
    source = jit.Path(jit.__file__).with_name('stance_kernel.py').resolve().stat()
    edited = os.stat_result((*source[:6], source.st_size + 1, *source[7:]))
    real_stat = jit.Path.stat
    monkeypatch.setattr(jit.Path, 'stat', lambda self, **kw: edited if self.name == (
        'stance_kernel.py') else real_stat(self, **kw))
    assert jit.ready_stamp() != stamp
    assert jit.main([]) == 0 and len(calls) == 2
