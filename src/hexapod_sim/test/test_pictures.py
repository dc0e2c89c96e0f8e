"""Pictures: TinyRenderer frames of a short run, an animated GIF, the top-down map, MP4."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from hexapod_planner.model import WalkingModel
from hexapod_sim.bringup.record import record_walk
from hexapod_sim.physics import camera
from hexapod_sim.physics.camera import CameraConfig, FrameRecorder, save_png, write_gif
from sim_terrains import mined_terrain


def test_a_short_run_renders_frames_a_gif_and_a_topdown_map(tmp_path):
    model = WalkingModel(mined_terrain([(1.3, 0.3, 0.03)]))
    small = CameraConfig(width=96, height=64)
    result = record_walk(model, tmp_path, steps=2, frame_interval=0.25, camera=small,
                         png_every=2)
    assert len(result.log.outcomes) == 2 and all(o.executed for o in result.log.outcomes)
    assert result.frames and all(path.stat().st_size > 0 for path in result.frames)
    first = iio.imread(result.frames[0])
    assert first.shape == (64, 96, 3)
    assert first.std() > 5, 'a frame should show something, not a flat colour'
    animation = iio.imread(result.gif, index=None)
    assert animation.shape[0] >= 10 and animation.shape[1:3] == (64, 96)
    assert not np.array_equal(animation[0], animation[-1]), 'the robot should move'
    assert result.topdown is not None and result.topdown.stat().st_size > 1000
    # Six start feet and three swing landings per tripod step.
    assert len(result.log.footholds) == 6 + 3 * 2


def test_frame_recorder_and_writers(tmp_path):
    from hexapod_sim.execution.backends import PyBulletBackend
    from sim_terrains import flat_terrain

    recorder = FrameRecorder(config=CameraConfig(width=32, height=24), limit=2)
    with PyBulletBackend(WalkingModel(flat_terrain()), settle_duration=0.0) as backend:
        for _ in range(3):
            recorder(backend)
            backend.client.resetBasePositionAndOrientation(
                backend.robot.body, [0.8, 0.6, 0.3], [0, 0, 0, 1])  # distinct frames
    assert len(recorder.frames) == 2
    save_png(recorder.frames[0], tmp_path / 'a' / 'frame.png')
    write_gif(recorder.frames, tmp_path / 'run.gif', fps=5)
    assert iio.imread(tmp_path / 'run.gif', index=None).shape[0] == 2
    with pytest.raises(ValueError):
        write_gif([], tmp_path / 'empty.gif')


def test_mp4_is_skipped_with_a_message_without_imageio_ffmpeg(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(camera, 'mp4_available', lambda: False)
    frames = [np.zeros((24, 32, 3), np.uint8)] * 2
    assert camera.write_mp4(frames, tmp_path / 'run.mp4') is None
    assert 'imageio-ffmpeg' in capsys.readouterr().err
    assert not (tmp_path / 'run.mp4').exists()
