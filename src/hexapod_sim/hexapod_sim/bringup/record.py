"""Record a short PyBullet walk as pictures: PNG frames, an animated GIF, a top-down map.

``python -m hexapod_sim.bringup.record --terrain minefield --steps 6 --out /tmp/run`` writes
``frame_000.png`` ..., ``walk.gif`` (and ``walk.mp4`` when imageio-ffmpeg is installed),
and ``topdown.png`` with every foothold of the walk.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path
import sys
from typing import Sequence

from hexapod_planner.geometry import load_geometry
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Terrain
from ..execution.backends import PyBulletBackend
from ..execution.walk import run_walk, WalkLog
from ..physics.camera import (CameraConfig, FrameRecorder, save_png, write_gif, write_mp4,
                              write_topdown)


@dataclass
class Recording:
    """The files a recording wrote, and the walk it recorded."""

    log: WalkLog
    frames: list[Path] = field(default_factory=list)
    gif: Path | None = None
    mp4: Path | None = None
    topdown: Path | None = None


def record_walk(model: WalkingModel, out: str | Path, *, steps: int = 6, fps: float = 10.0,
                frame_interval: float = 0.1, png_every: int = 1, mp4: bool = False,
                camera: CameraConfig | None = None, step_duration: float = 1.0,
                topdown: bool = True) -> Recording:
    """Walk ``steps`` steps on PyBullet, recording frames; write PNGs, a GIF and a map."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    recorder = FrameRecorder(config=camera)
    with PyBulletBackend(model, on_frame=recorder, frame_interval=frame_interval,
                         step_duration=step_duration) as backend:
        recorder(backend)
        log = run_walk(backend, steps=steps, reset=False)
        recorder(backend)
        final_feet, final_pose = backend.feet, backend.body_pose
    result = Recording(log=log)
    for index, frame in enumerate(recorder.frames[::max(1, png_every)]):
        result.frames.append(save_png(frame, out / f'frame_{index:03d}.png'))
    if recorder.frames:
        result.gif = write_gif(recorder.frames, out / 'walk.gif', fps=fps)
        if mp4:
            result.mp4 = write_mp4(recorder.frames, out / 'walk.mp4', fps=fps)
    if topdown:
        result.topdown = write_topdown(
            model.terrain, out / 'topdown.png', footholds=log.footholds, trail=log.trail,
            stance=final_feet, body=final_pose,
            title=f'{model.terrain.name}: {len(log.outcomes)} PyBullet steps, every foothold')
    return result


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(prog='python -m hexapod_sim.bringup.record',
                                     description=__doc__)
    parser.add_argument('--terrain', default='minefield',
                        help='generator spec (default minefield)')
    parser.add_argument('--seed', type=int, default=None)
    parser.add_argument('--geometry', default='', help='geometry YAML (default: built-in)')
    parser.add_argument('--steps', type=int, default=6)
    parser.add_argument('--fps', type=float, default=10.0)
    parser.add_argument('--png-every', type=int, default=5, help='write every Nth frame as PNG')
    parser.add_argument('--mp4', action='store_true',
                        help='also write an MP4 (needs imageio-ffmpeg)')
    parser.add_argument('--out', default='sim_pictures', help='output folder')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Record a walk and print the files written."""
    args = build_parser().parse_args(argv)
    terrain: Terrain = generate(args.terrain, seed=args.seed)
    model = WalkingModel(terrain, load_geometry(args.geometry or None))
    result = record_walk(model, args.out, steps=args.steps, fps=args.fps,
                         png_every=args.png_every, mp4=args.mp4)
    print(f'{len(result.log.outcomes)} steps ({result.log.stopped}); '
          f'{len(result.frames)} PNG frames in {args.out}')
    for name in ('gif', 'mp4', 'topdown'):
        if getattr(result, name) is not None:
            print(f'{name}: {getattr(result, name)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
