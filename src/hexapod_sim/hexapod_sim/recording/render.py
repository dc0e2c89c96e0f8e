"""A picture of a recorded walk, drawn from the MCAP bag alone (``hexapod_bag_render``).

Top-down: the footprint map (safe, forbidden, unknown cells) over the elevation, the mines
from the markers, the feet of every stance and the body trail, both from the recorded TF
(``/tf_static`` and ``/tf`` chained up to ``map``, as Foxglove and RViz do).  Below it, the
stability margin and the body advance of every executed step from the step outcomes.  So
the picture shows what the recording holds, nothing the launcher remembered::

    hexapod_bag_render report/walk.mcap report/walk_from_bag.png
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path
import sys
from typing import Sequence

import numpy as np

from hexapod_msgs_py import names
from hexapod_msgs_py.bag import read_bag
from hexapod_msgs_py.domain import FrameTransform
from hexapod_msgs_py.legs import LEG_NAMES
from ..physics.frames import chain_to_root


@dataclass
class RecordedWalk:
    """What a bag holds about a walk, as numpy arrays in the map frame."""

    grid: np.ndarray | None = None
    elevation: np.ndarray | None = None
    resolution: float = 0.0
    origin: tuple[float, float] = (0.0, 0.0)
    #: (x, y, radius) of every mine marker.
    mines: list[tuple[float, float, float]] = field(default_factory=list)
    #: Per stance: body position (3,) and foot centres (6, 3), from TF.
    bodies: list[np.ndarray] = field(default_factory=list)
    feet: list[np.ndarray] = field(default_factory=list)
    #: Per executed step: (step, margin, body advance, predicted advance).
    steps: list[tuple[int, float, float, float]] = field(default_factory=list)


def frame_transforms(msg) -> list[FrameTransform]:
    """Return a ``tf2_msgs/TFMessage``'s transforms as :class:`FrameTransform` values."""
    return [FrameTransform(t.header.frame_id, t.child_frame_id,
                           (t.transform.translation.x, t.transform.translation.y,
                            t.transform.translation.z),
                           (t.transform.rotation.x, t.transform.rotation.y,
                            t.transform.rotation.z, t.transform.rotation.w))
            for t in msg.transforms]


def read_walk(path: str | Path) -> RecordedWalk:
    """Return the map, mines, TF-derived stances and step figures of a bag."""
    walk = RecordedWalk()
    static: list[FrameTransform] = []
    for record in read_bag(path, [names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC,
                                  names.MARKERS_TOPIC, names.TF_STATIC_TOPIC, names.TF_TOPIC,
                                  names.STEP_OUTCOME_TOPIC]):
        msg = record.message
        if record.topic == names.FOOTPRINT_MAP_TOPIC:
            info = msg.info
            walk.grid = np.array(msg.data, dtype=np.int16).reshape(info.height, info.width)
            walk.resolution = float(info.resolution)
            walk.origin = (info.origin.position.x, info.origin.position.y)
        elif record.topic == names.ELEVATION_TOPIC:
            walk.elevation = np.frombuffer(bytes(msg.data), dtype='<f4').reshape(
                msg.height, msg.width)
        elif record.topic == names.MARKERS_TOPIC:
            walk.mines = [(m.pose.position.x, m.pose.position.y, m.scale.x / 2)
                          for m in msg.markers if m.ns == 'mines' and m.action == 0]
        elif record.topic == names.TF_STATIC_TOPIC:
            static = frame_transforms(msg)
        elif record.topic == names.TF_TOPIC and static:
            chain = static + frame_transforms(msg)
            walk.bodies.append(chain_to_root(chain, names.BASE_FRAME)[0])
            walk.feet.append(np.array([chain_to_root(chain, f'{leg}_foot_link')[0]
                                       for leg in LEG_NAMES]))
        elif record.topic == names.STEP_OUTCOME_TOPIC:
            values = {v.key: v.value for v in msg.status[0].values}
            if values.get('executed') == 'true':
                walk.steps.append((int(values['step']), float(values['margin']),
                                   float(values['body_advance']),
                                   float(values['predicted_advance'])))
    return walk


def render_walk(walk: RecordedWalk, out: str | Path, *, title: str = '') -> Path:
    """Draw a recorded walk into a PNG; return its path."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle

    fig, (top, figures) = plt.subplots(2, 1, figsize=(12, 6.2),
                                       gridspec_kw={'height_ratios': [1.5, 1]})
    if walk.grid is not None:
        rows, cols = walk.grid.shape
        extent = (walk.origin[0], walk.origin[0] + cols * walk.resolution,
                  walk.origin[1], walk.origin[1] + rows * walk.resolution)
        if walk.elevation is not None:
            top.imshow(walk.elevation, origin='lower', extent=extent, cmap='Greys', alpha=0.5)
        classes = np.where(walk.grid < 0, 2, np.where(walk.grid >= 50, 1, 0))
        overlay = np.ma.masked_equal(classes, 0)
        top.imshow(overlay, origin='lower', extent=extent, alpha=0.55, vmin=0, vmax=2,
                   cmap=ListedColormap(['white', '#d62728', '#7f7f7f']))
    for x, y, radius in walk.mines:
        top.add_patch(Circle((x, y), radius, color='#8b0000', zorder=3))
    colours = plt.get_cmap('tab10')
    if walk.feet:
        feet = np.array(walk.feet)
        for leg, name in enumerate(LEG_NAMES):
            top.scatter(feet[:, leg, 0], feet[:, leg, 1], s=14, color=colours(leg), zorder=4,
                        label=f'{name} foot (TF)')
        bodies = np.array(walk.bodies)
        top.plot(bodies[:, 0], bodies[:, 1], '-o', color='black', ms=3, lw=1.5, zorder=5,
                 label='body trail (TF)')
    top.set_aspect('equal')
    top.set_xlabel('map x (m)')
    top.set_ylabel('map y (m)')
    top.legend(loc='upper right', fontsize=7, ncol=4)
    top.set_title(title or f'recorded walk: {len(walk.bodies)} stances from /tf, '
                  f'{len(walk.mines)} mines')
    if walk.steps:
        steps = np.array(walk.steps)
        figures.plot(steps[:, 0], steps[:, 1], '-o', ms=3, label='stability margin (m)')
        figures.plot(steps[:, 0], steps[:, 2], '-s', ms=3, label='body advance (m)')
        figures.plot(steps[:, 0], steps[:, 3], ':', label='predicted advance (m)')
        figures.axhline(0.0, color='grey', lw=0.5)
    figures.set_xlabel('step')
    figures.legend(loc='upper right', fontsize=8)
    figures.set_title('from /hexapod/step_outcome')
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``hexapod_bag_render``."""
    parser = argparse.ArgumentParser(prog='hexapod_bag_render', description=__doc__.split(
        '\n\n')[0])
    parser.add_argument('bag', help='MCAP file, e.g. report/walk.mcap')
    parser.add_argument('png', nargs='?', default=None,
                        help='picture to write (default: next to the bag, *_from_bag.png)')
    args = parser.parse_args(argv)
    bag = Path(args.bag)
    if not bag.is_file():
        print(f'hexapod_bag_render: {bag}: no such file', file=sys.stderr)
        return 2
    walk = read_walk(bag)
    if not walk.bodies:
        print(f'hexapod_bag_render: {bag}: no /tf and /tf_static stances recorded',
              file=sys.stderr)
        return 1
    out = render_walk(walk, args.png or bag.with_name(bag.stem + '_from_bag.png'))
    print(f'hexapod_bag_render: {len(walk.bodies)} stances, {len(walk.steps)} steps -> {out}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
