"""``hexapod_walk_watch``: wait for the walk to end, then exit (0 at the goal, 1 otherwise).

``ros2 launch hexapod_sim hexapod.launch.py`` starts it with ``stop_at_goal:=true`` (the
default) and shuts the whole launch down when it exits, as ``hexapod_launch`` stops the
nodes at the goal; ``stop_at_goal:=false`` leaves the graph up after the walk.  The end of
a walk is the first step outcome that reached the goal, deadlocked or says ``walk_ended``
(the step budget used up).
"""

from __future__ import annotations

from typing import Any, Sequence

from hexapod_msgs_py.domain import StepOutcome

EXIT_GOAL, EXIT_NOT_REACHED = 0, 1


def walk_end(outcome: StepOutcome) -> tuple[int, str] | None:
    """Return (exit code, what happened) when ``outcome`` ends the walk, else None."""
    if outcome.reached_goal:
        return EXIT_GOAL, f'goal reached at step {outcome.step}'
    if outcome.deadlock:
        return EXIT_NOT_REACHED, f'deadlock at step {outcome.step}'
    ended = outcome.extras.get('walk_ended', '')
    if ended and ended.lower() not in ('false', '0'):
        return EXIT_NOT_REACHED, f'the walk ended at step {outcome.step}: {ended}'
    return None


def watch(args: Sequence[str] | None = None) -> int:
    """Spin until a step outcome ends the walk; return its exit code (0 on a signal)."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import ExternalShutdownException

    from hexapod_msgs_py import names
    from hexapod_msgs_py.conversions import step_outcome_from_msg
    from hexapod_msgs_py.node_tools import default_discovery_environment, die_with_parent
    from hexapod_msgs_py.qos import qos_for_topic

    die_with_parent()
    default_discovery_environment()
    rclpy.init(args=args)
    node = rclpy.create_node('hexapod_walk_watch')
    result: list[tuple[int, str]] = []

    def on_outcome(msg: Any) -> None:
        try:
            end = walk_end(step_outcome_from_msg(msg))
        except ValueError as error:
            node.get_logger().warning(f'dropped a step outcome: {error}')
            return
        if end is not None and not result:
            result.append(end)

    node.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, on_outcome,
                             qos_for_topic(names.STEP_OUTCOME_TOPIC))
    node.get_logger().info('waiting for the walk to end (stop_at_goal)')
    try:
        while rclpy.ok() and not result:
            rclpy.spin_once(node, timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    code = EXIT_GOAL
    if result:
        code, what = result[0]
        node.get_logger().info(f'{what}: stopping the launch')
    node.destroy_node()
    rclpy.try_shutdown()
    return code


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``hexapod_walk_watch`` (``-h``/``--help``: the docstring, no ROS)."""
    import sys

    argv = list(sys.argv[1:] if args is None else args)
    own = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    if '-h' in own or '--help' in own:
        print('usage: hexapod_walk_watch [--ros-args ...]\n\n' + __doc__.strip())
        return 0
    return watch(None if args is None else ['hexapod_walk_watch', *argv])


if __name__ == '__main__':
    raise SystemExit(main())
