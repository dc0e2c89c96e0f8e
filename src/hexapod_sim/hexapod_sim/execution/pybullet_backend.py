"""The PyBullet backend: the URDF on the terrain heightfield, legs driven by IK, all measured.

The legs follow the swing trajectory by IK on position-controlled joints while the stance
legs carry the body forward (or turn it); the robot settles, and feet, body, contacts and
the stability margin are measured from the physics (:class:`_Sensing` samples the contacts).
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from hexapod_msgs_py.domain import GaitDecision, Point3
from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_planner.stability import stability_margin
from hexapod_planner.turning import TurnStep
from hexapod_terrain.grid import CellClass, Terrain
from .backend_base import _lift_mask, _turn_extras, Backend
from .interlock import SafetyInterlock
from .landing import landing_extras
from .outcome import Cell, SimOutcome
from ..physics.kinematics import JOINT_NAMES, LegLimits, map_to_body, yaw_matrix
from ..physics.robot import DriveConfig, SimRobot
from ..physics.trajectory import StepPlan
from ..physics.world import SimWorld, WorldConfig


class PyBulletBackend(Backend):
    """Physics: the URDF on the terrain heightfield, legs driven by IK, outcome measured."""

    name = 'pybullet'

    def __init__(self, model: WalkingModel, *, gui: bool = False, step_duration: float = 1.0,
                 lift_height: float | None = None, settle_duration: float = 0.25,
                 lift_fraction: float = 0.2, control_every: int = 2, sense_every: int = 4,
                 world_config: WorldConfig | None = None, drive: DriveConfig | None = None,
                 limits: LegLimits | None = None, interlock: SafetyInterlock | None = None,
                 detect_deadlock: bool = True, texture: bool = True,
                 on_frame: Callable[['PyBulletBackend'], None] | None = None,
                 frame_interval: float = 0.1, world_terrain: Terrain | None = None) -> None:
        """Build the world and the robot, and put it in the model's initial stance.

        ``step_duration`` and ``settle_duration`` are simulated seconds; ``lift_height``
        defaults to the geometry's; the IK runs every ``control_every`` physics steps and
        contacts are sampled every ``sense_every``.  ``on_frame`` (e.g. a
        :class:`hexapod_sim.physics.camera.FrameRecorder`) is called every ``frame_interval``
        simulated seconds during a step, to record a run.  ``world_terrain`` is the ground
        the physics is built on (a sensed walk's truth; default the model's terrain).
        """
        super().__init__(model, interlock=interlock, limits=limits,
                         detect_deadlock=detect_deadlock)
        if step_duration <= 0 or settle_duration < 0:
            raise ValueError('step_duration must be > 0 and settle_duration >= 0 seconds')
        if control_every < 1 or sense_every < 1:
            raise ValueError('control_every and sense_every: expected integers >= 1')
        self.step_duration = float(step_duration)
        self.settle_duration = float(settle_duration)
        self.lift_height = float(self.geometry.lift_height if lift_height is None else lift_height)
        if self.lift_height < 0:
            raise ValueError(f'lift_height: must be >= 0, got {self.lift_height!r}')
        self.lift_fraction = float(lift_fraction)
        self.control_every = int(control_every)
        self.sense_every = int(sense_every)
        self.on_frame = on_frame
        self.frame_interval = float(frame_interval)
        self.world = SimWorld(model.terrain if world_terrain is None else world_terrain,
                              gui=gui, config=world_config, texture=texture)
        try:
            self.robot = SimRobot(self.world, self.geometry, limits=limits, drive=drive)
        except Exception:
            self.world.close()
            raise
        self._pad = np.array([0.0, 0.0, self.geometry.foot_radius])
        self._last_frame = -math.inf
        self.reset()

    # -- state --------------------------------------------------------------------------------
    def reset(self, state: WalkState | None = None) -> None:
        """Place the robot at a model stance with its feet on the footholds, and settle."""
        state = state or self.model.initial_state()
        feet = np.array(self.model.feet_points(state), dtype=float)
        pose = self.model.body_pose(state)
        body = np.array([pose.x, pose.y, feet[:, 2].mean() + self.geometry.standing_height])
        angles, ok = self._ik(feet, body, pose.yaw)
        if not ok.all():
            legs = ', '.join(LEG_NAMES[leg] for leg in np.flatnonzero(~ok))
            raise ValueError(f'reset: the stance is out of reach of legs {legs}')
        self.robot.reset(position=body, yaw=pose.yaw, angles=angles)
        self._hold = angles
        self._run(round(self.settle_duration / self.world.time_step), None)
        self.stance_index = 0

    @property
    def feet(self) -> tuple[Point3, ...]:
        """Measured feet: the pad centres from the link states, lowered by the foot radius."""
        return tuple(tuple(float(v) for v in foot) for foot in self._measure_feet())

    @property
    def body_position(self) -> Point3:
        """Measured body centre, map frame."""
        position, _ = self.robot.base_pose()
        return tuple(float(v) for v in position)

    @property
    def body_rpy(self) -> Point3:
        """Measured body roll, pitch and yaw, radians."""
        return self.robot.base_rpy()

    @property
    def joint_positions(self) -> tuple[float, ...]:
        """Measured joint angles, :attr:`joint_names` order, radians."""
        return tuple(float(a) for a in self.robot.joint_angles().ravel())

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the world was built."""
        return self.world.sim_time

    @property
    def client(self):
        """The PyBullet client of the world (for cameras and debugging)."""
        return self.world.client

    def close(self) -> None:
        """Disconnect the physics client."""
        self.world.close()

    # -- execution ----------------------------------------------------------------------------
    def _measure_start(self) -> tuple[tuple[float, float], np.ndarray, np.ndarray, float]:
        """Return the wall and sim clocks, the measured feet, body position and yaw before a step."""  # noqa: E501 (one-line summary; shortening would reword it)
        started = (time.perf_counter(), self.world.sim_time)
        position, _ = self.robot.base_pose()
        return started, self._measure_feet(), position, self.robot.base_rpy()[2]

    def execute(self, decision: GaitDecision) -> SimOutcome:
        """Check the decision; run the step by IK on position-controlled joints; measure."""
        started, feet0, position0, yaw0 = self._measure_start()
        lift = np.array(decision.lift, dtype=bool)
        targets = np.array(decision.targets, dtype=float)
        advance = float(decision.body_advance)
        body_end_xy = self._body_goal(position0, advance)
        verdict = self.interlock.check(decision, feet=feet0, body_xy=position0[:2], yaw=yaw0,
                                       body_end_xy=body_end_xy)
        if not verdict.ok:
            return self.refused(decision, verdict)
        feet_end = np.where(lift[:, None], targets, feet0)
        plan = self._plan(feet0, feet_end, lift, position0, yaw0, body_end_xy,
                          self.model.start.yaw)
        return self._perform(plan, step=decision.step, stamp_ns=decision.stamp_ns,
                             predicted_advance=advance, predicted_margin=float(decision.margin),
                             started=started)

    def execute_turn_step(self, step: TurnStep) -> SimOutcome:
        """Check a turn step; swing the legs by IK while the stance legs turn the body; measure."""  # noqa: E501 (one-line summary; shortening would reword it)
        started, feet0, position0, yaw0 = self._measure_start()
        verdict = self.interlock.check_turn(step, feet=feet0, body_xy=position0[:2], yaw=yaw0)
        if not verdict.ok:
            return self._refused_turn(step, verdict)
        lift = _lift_mask(step)
        feet_end = np.where(lift[:, None], np.array(step.feet_after, dtype=float), feet0)
        after = step.body_after
        yaw_end = yaw0 + math.remainder(after.yaw - yaw0, math.tau)
        plan = self._plan(feet0, feet_end, lift, position0, yaw0,
                          np.array([after.x, after.y]), yaw_end)
        return self._perform(plan, step=self.stance_index, stamp_ns=0, predicted_advance=0.0,
                             predicted_margin=float(step.margin),
                             started=started, turn=step)

    def _plan(self, feet0: np.ndarray, feet_end: np.ndarray, lift: np.ndarray,
              position0: np.ndarray, yaw0: float, body_end_xy: np.ndarray,
              yaw_end: float) -> StepPlan:
        """Return the motion of one step from the measured stance to the planned end."""
        h = self.geometry.standing_height
        body_start = np.array([position0[0], position0[1], feet0[:, 2].mean() + h])
        body_end = np.array([*body_end_xy, feet_end[:, 2].mean() + h])
        return StepPlan(body_start=body_start, body_end=body_end, yaw_start=yaw0,
                        yaw_end=yaw_end, feet_start=feet0, feet_end=feet_end, swing=lift,
                        lift_height=self.lift_height, lift_fraction=self.lift_fraction)

    def _perform(self, plan: StepPlan, *, step: int, stamp_ns: int, predicted_advance: float,
                 predicted_margin: float, started: tuple[float, float],
                 turn: TurnStep | None = None) -> SimOutcome:
        """Run a checked step plan (of a turn step, if given), settle, and measure."""
        started_wall, started_sim = started
        feet_end = plan.feet_end
        position0, _ = self.robot.base_pose()
        sensing = _Sensing(self)
        steps = max(1, round(self.step_duration / self.world.time_step))
        self._run(steps, sensing, plan=plan)
        self._run(round(self.settle_duration / self.world.time_step), sensing)
        self.stance_index += 1
        landing, replaced = self.check_landing(feet_end, sensing)

        feet1 = self._measure_feet()
        position1, _ = self.robot.base_pose()
        displacement = position1 - position0
        failures = sensing.failures + self._joint_limit_hits()
        if turn is None:
            goal, deadlock, extras = self.goal_and_deadlock()
        else:
            # Mid-turn the stance belongs to no segment's model: no goal, no deadlock test.
            goal, deadlock = False, False
            extras = _turn_extras(turn, plan.yaw_start, self.body_rpy[2])
        extras['final_margin'] = f'{self._contact_margin(sensing.last_support):.6f}'
        extras.update(landing_extras(landing, replaced))
        return SimOutcome(
            step=step, stamp_ns=stamp_ns, executed=True, reason='',
            body_advance=float(displacement[:2] @ self.direction),
            predicted_advance=predicted_advance,
            margin=sensing.min_margin, predicted_margin=predicted_margin,
            feet=tuple(tuple(float(v) for v in foot) for foot in feet1),
            body_position=tuple(float(v) for v in position1), body_rpy=self.body_rpy,
            body_displacement=tuple(float(v) for v in displacement),
            touched_cells=tuple(tuple(cells) for cells in sensing.touched),
            forbidden_contact=sensing.forbidden, mine_contact=sensing.mine,
            body_contact=sensing.body_contact, contact_events=tuple(sensing.events),
            ik_failures=tuple(failures),
            foot_errors=tuple(float(e) for e in np.hypot(*(feet1 - feet_end)[:, :2].T)),
            reached_goal=goal, deadlock=deadlock, sim_time=self.world.sim_time - started_sim,
            wall_time=time.perf_counter() - started_wall, backend=self.name, extras=extras)

    def _run(self, steps: int, sensing: '_Sensing | None', *,
             plan: StepPlan | None = None) -> None:
        """Step the physics ``steps`` times, following ``plan`` or holding the last command."""
        world, robot = self.world, self.robot
        tick = self.control_every * world.time_step
        for k in range(steps):
            if plan is not None and k % self.control_every == 0:
                phase = min(1.0, (k + self.control_every) / steps)
                local = self._leg_targets(plan, phase)
                angles, ok = self.kinematics.solve(local)
                if not ok.all() and sensing is not None:
                    sensing.ik_failed(local, phase)
                robot.command(angles, (angles - self._hold) / tick)
                self._hold = angles
            elif k == 0:
                robot.command(self._hold)
            world.step()
            if sensing is not None and k % self.sense_every == 0:
                sensing.sample()
            due = world.sim_time - self._last_frame >= self.frame_interval
            if self.on_frame is not None and due:
                self._last_frame = world.sim_time
                self.on_frame(self)
        if sensing is not None:
            sensing.sample()

    def _place_again(self, legs: tuple[int, ...], targets: np.ndarray,
                     sensing: object) -> list[int]:
        """Lift each foot of ``legs`` alone and place it on its target again; return those moved.

        A foot is placed again only when its target is a foothold (the planning margin) and
        the other five feet hold the body with the stability margin meanwhile; the body
        stays where it stands.
        """
        replaced = []
        g = self.geometry
        for leg in legs:
            target = targets[leg]
            if not self.interlock.footholds.is_foothold(float(target[0]), float(target[1])):
                continue
            feet0 = self._measure_feet()
            position, _ = self.robot.base_pose()
            others = [tuple(feet0[k, :2]) for k in range(NUM_LEGS) if k != leg]
            if stability_margin(others, (position[0], position[1])) < g.stability_margin:
                continue
            swing = np.zeros(NUM_LEGS, dtype=bool)
            swing[leg] = True
            yaw = self.robot.base_rpy()[2]
            feet_end = np.where(swing[:, None], targets, feet0)
            plan = self._plan(feet0, feet_end, swing, position, yaw, position[:2], yaw)
            steps = max(1, round(self.step_duration / self.world.time_step))
            self._run(steps, sensing, plan=plan)
            self._run(round(self.settle_duration / self.world.time_step), sensing)
            replaced.append(leg)
        return replaced

    def _body_goal(self, position: np.ndarray, advance: float) -> np.ndarray:
        """Return where the body should end a step of ``advance`` from ``position`` (map xy).

        Where the model puts it: on the walking line, at the body sample nearest the measured
        start plus the advance; so the stance legs correct the lateral and sub-sample drift
        of earlier steps (and the yaw, see the plan) instead of letting it pile up.
        """
        start = np.array([self.model.start.x, self.model.start.y])
        ds = self.model.step_size
        along = round(float((position[:2] - start) @ self.direction) / ds) * ds + advance
        return start + self.direction * along

    def _leg_targets(self, plan: StepPlan, phase: float) -> np.ndarray:
        """Return the foot centres (6, 3) in the body frame that the legs should reach now.

        Stance legs: the planned (fixed) feet seen from the planned body pose, so that they
        push the body along its plan.  Swing legs: the planned foot point seen from the
        measured body pose, so that the foot lands on its foothold even when the body is a
        little off its plan.
        """
        feet = plan.feet_at(phase) + self._pad
        stance = map_to_body(feet, position=plan.body_at(phase),
                             rotation=yaw_matrix(plan.yaw_at(phase)))
        if not plan.swing.any():
            return stance
        position, rotation = self.robot.base_pose()
        swing = map_to_body(feet, position=position, rotation=rotation)
        return np.where(plan.swing[:, None], swing, stance)

    def _ik(self, feet: np.ndarray, body: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """Return joint angles (6, 3) and an ok mask that put ground points under a level body."""
        local = map_to_body(feet + self._pad, position=body, rotation=yaw_matrix(yaw))
        return self.kinematics.solve(local)

    def _measure_feet(self) -> np.ndarray:
        """Return the feet (6, 3) as the model means them: under the pad centre, one radius down.

        The contact point itself is not used: on a slope it lies off to the side of the pad
        centre by up to ``foot_radius * sin(slope)``, while a foothold names the pad centre.
        """
        return self.robot.foot_centres() - self._pad

    def _contact_margin(self, support: dict[int, np.ndarray]) -> float:
        """Return the margin of the robot's centre of mass over the feet in ground contact."""
        if len(support) < 3:
            return -math.inf
        com = self.robot.centre_of_mass()
        return stability_margin([tuple(p[:2]) for p in support.values()], (com[0], com[1]))

    def _joint_limit_hits(self) -> list[str]:
        """Return the joints measured beyond their limits (by more than 0.01 rad)."""
        angles = self.robot.joint_angles().ravel()
        return [f'{name}: at {math.degrees(a):.1f} deg, beyond its limits'
                for name, a, low, high
                in zip(JOINT_NAMES, angles, self.robot.lower, self.robot.upper)
                if a < low - 0.01 or a > high + 0.01]


class _Sensing:
    """Accumulates the contact measurements of one step of the PyBullet backend."""

    #: Samples a foot stays counted as support after its last contact.
    DEBOUNCE = 3

    def __init__(self, backend: PyBulletBackend) -> None:
        self.backend = backend
        self.touched: list[dict[Cell, None]] = [{} for _ in range(NUM_LEGS)]
        self.events: list[str] = []
        self.failures: list[str] = []
        self.forbidden = False
        self.mine = False
        self.body_contact = False
        self.min_margin = math.inf
        self.last_support: dict[int, np.ndarray] = {}
        self._recent: list[dict[int, np.ndarray]] = []
        self._failed_legs: set[int] = set()

    def _event(self, text: str) -> None:
        if text not in self.events:
            self.events.append(text)

    def sample(self) -> None:
        """Read the contacts now: cells touched, forbidden and mine contacts, margin."""
        backend = self.backend
        robot, world, terrain = backend.robot, backend.world, backend.model.terrain
        support: dict[int, list] = {}
        for contact in robot.contacts():
            leg = robot.foot_leg(contact.link)
            label = robot.link_label(contact.link)
            if world.is_mine(contact.other):
                self.mine = self.forbidden = True
                mine = world.mine_bodies[contact.other]
                self._event(f'{label} touched the mine at ({mine.x:.3f}, {mine.y:.3f})')
                continue
            if contact.other != world.ground:
                continue
            x, y, _ = contact.position
            cell = terrain.cell_of(x, y)
            cls = terrain.class_at(x, y)
            if cls != CellClass.SAFE:
                self.forbidden = True
                self.mine |= cls == CellClass.MINE
                self._event(f'{label} touched a {cls.name.lower()} cell {cell}')
            if leg is None:
                self.body_contact = True
                self._event(f'{label} touched the ground at ({x:.3f}, {y:.3f})')
                continue
            if cell is not None:
                self.touched[leg][cell] = None
            support.setdefault(leg, []).append(contact.position)
        self.last_support = {leg: np.mean(points, axis=0) for leg, points in support.items()}
        # A foot counts as support for a few samples after its last contact: a pad resting on
        # the ground flickers in and out of the 2 mm contact band without carrying less.
        self._recent.append(self.last_support)
        del self._recent[:-self.DEBOUNCE]
        held: dict[int, np.ndarray] = {}
        for sample in self._recent:
            held.update(sample)
        self.min_margin = min(self.min_margin, backend._contact_margin(held))

    def ik_failed(self, local: np.ndarray, phase: float) -> None:
        """Record, once per leg, why the IK could not reach body-frame foot centres (6, 3)."""
        for solution in self.backend.kinematics.inverse(local):
            if not solution.ok and solution.leg not in self._failed_legs:
                self._failed_legs.add(solution.leg)
                self.failures.append(f'{solution.reason} (at phase {phase:.2f})')
