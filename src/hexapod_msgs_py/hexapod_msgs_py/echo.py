"""``hexapod_echo``: print a topic's messages like ``ros2 topic echo``, for a pip install.

The pip-installed ROS 2 wheels have rclpy but no ros2cli, so this is the inspection tool
of that environment::

    hexapod_echo /hexapod/leg_state            # until Ctrl-C
    hexapod_echo /terrain/footprint_map --once  # a latched map, even if published long ago
    hexapod_echo /hexapod/step_outcome --count 5 --timeout 30

It waits until a publisher of the topic is discovered, imports the message class from the
advertised type (``pkg/msg/Type`` -> ``pkg.msg.Type``), subscribes with the publishers'
reliability and durability (so a transient-local map is received by a late echo), and
prints each message field by field in YAML, followed by ``---``.  Arrays of numbers are
written on one line and cut after ``--truncate-length`` items (``'...'`` marks the cut)
unless ``--full``.  Exit codes: 0 done or interrupted, 1 timed out or the type could not be
loaded, 2 bad arguments (a topic name that is not one, a ``--bag`` that cannot be read or
does not record the topic).  Without ``--timeout`` it waits for a publisher as long as it
takes, and says so on stderr after :data:`WAIT_NOTICE_AFTER` seconds.
``ROS_AUTOMATIC_DISCOVERY_RANGE`` defaults to ``LOCALHOST``.

``hexapod_echo --bag report/walk.mcap /hexapod/step_outcome`` prints the messages recorded
on a topic of an MCAP bag (:mod:`hexapod_msgs_py.bag`) the same way, with no ROS graph: each
message is deserialized into its message class, or, for a type whose Python package is not
installed here (``/tf`` without tf2_msgs), decoded from the bag's schema.
"""

from __future__ import annotations

import argparse
from array import array
from collections.abc import Callable, Sequence
import importlib
import json
import math
import os
import re
import sys
import time
from typing import Any, TextIO

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args

from hexapod_msgs_py.arguments import positive_float, positive_int, topic_name

#: Items of an array and characters of a string shown before ``'...'``, unless ``--full``.
DEFAULT_TRUNCATE_LENGTH: int = 128
#: Seconds between two looks at the ROS graph while waiting for a publisher.
GRAPH_POLL_PERIOD: float = 0.1
#: History depth of the subscription, at least; more when a latched publisher keeps more.
MIN_DEPTH: int = 10

#: Seconds without a publisher after which the echo says on stderr that it keeps waiting.
WAIT_NOTICE_AFTER: float = 2.0

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2

_TYPE_NAME = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Z][A-Za-z0-9_]*)$')
_PLAIN = re.compile(r'^[A-Za-z_/][A-Za-z0-9_./+=()<>*~^-]*( [A-Za-z0-9_./+=()<>*~^-]+)*$')
_RESERVED = {'true', 'false', 'yes', 'no', 'on', 'off', 'null', 'y', 'n', '~'}
_TRUNCATED = "'...'"


# Message classes and QoS -------------------------------------------------------------------

def import_message_type(type_name: str) -> type:
    """Return the message class of ``'pkg/msg/Type'`` (or ``'pkg/Type'``) by importing it."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise ValueError(f'type: expected a message type like pkg/msg/Type, got {type_name!r}')
    package, name = match.groups()
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError as error:
        raise ValueError(f'type {type_name!r}: cannot import {package}.msg ({error}); '
                         f'is the interface package installed in this Python?') from None
    message_class = getattr(module, name, None)
    if not isinstance(message_class, type):
        raise ValueError(f'type {type_name!r}: {package}.msg has no message {name!r}')
    return message_class


def choose_qos(publishers: Sequence[QoSProfile]) -> tuple[QoSProfile, list[str]]:
    """Return a subscription QoS that matches every publisher, and notes on what it gives up.

    Reliable and transient local only when every publisher offers them: a reliable or
    transient-local subscription does not match a best-effort or volatile publisher.
    """
    notes: list[str] = []
    reliable = all(qos.reliability == ReliabilityPolicy.RELIABLE for qos in publishers)
    latched = all(qos.durability == DurabilityPolicy.TRANSIENT_LOCAL for qos in publishers)
    if not publishers:
        reliable, latched = True, False
    if publishers and not reliable and any(
            qos.reliability == ReliabilityPolicy.RELIABLE for qos in publishers):
        notes.append('some publishers are best effort, so the subscription is best effort')
    if publishers and not latched and any(
            qos.durability == DurabilityPolicy.TRANSIENT_LOCAL for qos in publishers):
        notes.append('some publishers are volatile, so latched messages are not replayed')
    depth = max([MIN_DEPTH] + [int(qos.depth) for qos in publishers
                               if qos.history == HistoryPolicy.KEEP_LAST])
    profile = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
    return profile, notes


# YAML-like formatting ----------------------------------------------------------------------

def _is_message(value: object) -> bool:
    return hasattr(type(value), 'get_fields_and_field_types')


def _is_sequence_type(type_text: str) -> bool:
    return type_text.startswith('sequence<') or type_text.endswith(']')


def _string(text: str, limit: int | None) -> str:
    if limit is not None and len(text) > limit:
        text = text[:limit] + '...'
    if text and _PLAIN.match(text) and text.lower() not in _RESERVED:
        return text
    if text.isprintable():
        return "'" + text.replace("'", "''") + "'"
    return json.dumps(text)


def _scalar(value: object, limit: int | None) -> str:
    if isinstance(value, (bool, np.bool_)):
        return 'true' if value else 'false'
    if isinstance(value, (bytes, bytearray)):
        return str(int.from_bytes(value, 'little')) if len(value) <= 8 else repr(bytes(value))
    if isinstance(value, (float, np.floating)):
        number = float(value)
        if math.isnan(number):
            return '.nan'
        if math.isinf(number):
            return '.inf' if number > 0 else '-.inf'
        return repr(number)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, str):
        return _string(value, limit)
    return _string(str(value), limit)


def _items(value: object) -> list[Any]:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, array):
        return value.tolist()
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    return list(value)  # type: ignore[call-overload]


def _message_lines(msg: Any, limit: int | None) -> list[str]:
    lines: list[str] = []
    for name, type_text in msg.get_fields_and_field_types().items():
        lines.extend(_field_lines(name, type_text, getattr(msg, name), limit))
    return lines


def _field_lines(name: str, type_text: str, value: Any, limit: int | None) -> list[str]:
    if _is_message(value):
        inner = _message_lines(value, limit)
        return [f'{name}:', *('  ' + line for line in inner)] if inner else [f'{name}: {{}}']
    if not _is_sequence_type(type_text):
        return [f'{name}: {_scalar(value, limit)}']
    items = _items(value)
    if not items:
        return [f'{name}: []']
    shown = items if limit is None else items[:limit]
    cut = len(shown) < len(items)
    if _is_message(items[0]):
        lines = [f'{name}:']
        for item in shown:
            inner = _message_lines(item, limit) or ['{}']
            lines.append('- ' + inner[0])
            lines.extend('  ' + line for line in inner[1:])
        if cut:
            lines.append(f'- {_TRUNCATED}  # {len(items)} items')
        return lines
    text = ', '.join(_flow_scalar(item, limit) for item in shown)
    if cut:
        return [f'{name}: [{text}, {_TRUNCATED}]  # {len(items)} items']
    return [f'{name}: [{text}]']


def _flow_scalar(value: object, limit: int | None) -> str:
    text = _scalar(value, limit)
    # A plain scalar may not hold a comma inside a flow sequence.
    if isinstance(value, str) and ',' in text and not text.startswith(("'", '"')):
        return "'" + text.replace("'", "''") + "'"
    return text


def format_message(msg: Any, *, truncate_length: int | None = DEFAULT_TRUNCATE_LENGTH) -> str:
    """Return ``msg`` as YAML text, field by field; ``truncate_length=None`` shows everything.

    >>> from std_msgs.msg import Header
    >>> print(format_message(Header(frame_id='map')))
    stamp:
      sec: 0
      nanosec: 0
    frame_id: map
    """
    lines = _message_lines(msg, truncate_length)
    return '\n'.join(lines) if lines else '{}'


def _decoded_lines(msg: Any, limit: int | None) -> list[str]:
    """Return YAML lines of a message decoded from a schema (fields in ``__slots__``)."""
    lines: list[str] = []
    for name in msg.__slots__:
        value = getattr(msg, name)
        if hasattr(value, '__slots__'):
            inner = _decoded_lines(value, limit)
            lines.extend([f'{name}:', *('  ' + line for line in inner)] if inner
                         else [f'{name}: {{}}'])
        elif isinstance(value, (list, tuple, bytes, bytearray, array, np.ndarray)):
            items = _items(value)
            shown = items if limit is None else items[:limit]
            if not items:
                lines.append(f'{name}: []')
            elif hasattr(items[0], '__slots__'):
                lines.append(f'{name}:')
                for item in shown:
                    inner = _decoded_lines(item, limit) or ['{}']
                    lines.extend(['- ' + inner[0], *('  ' + line for line in inner[1:])])
                if len(shown) < len(items):
                    lines.append(f'- {_TRUNCATED}  # {len(items)} items')
            else:
                text = ', '.join(_flow_scalar(item, limit) for item in shown)
                lines.append(f'{name}: [{text}, {_TRUNCATED}]  # {len(items)} items'
                             if len(shown) < len(items) else f'{name}: [{text}]')
        else:
            lines.append(f'{name}: {_scalar(value, limit)}')
    return lines


def echo_bag(path: str, topic: str, *, count: int | None, out: TextIO,
             truncate_length: int | None = DEFAULT_TRUNCATE_LENGTH) -> int:
    """Print the messages of ``topic`` recorded in the MCAP bag ``path``; return the exit code."""
    from rclpy.serialization import deserialize_message

    from hexapod_msgs_py.bag import bag_topics, read_bag
    try:
        topics = bag_topics(path)
    except (OSError, ValueError) as error:
        return _fail(f'--bag {path}: {error}', EXIT_USAGE)
    except Exception as error:  # noqa: BLE001 - the mcap reader's own errors: not an MCAP file
        return _fail(f'--bag {path}: not a readable MCAP file ({type(error).__name__}: {error})',
                     EXIT_USAGE)
    if topic not in topics:
        return _fail(f'--bag {path}: no topic {topic}; it records '
                     f'{", ".join(sorted(topics)) or "nothing"}', EXIT_USAGE)
    try:
        message_class: type | None = import_message_type(topics[topic][0])
    except ValueError:
        message_class = None  # not installed here: print what the bag's schema decodes
    printed = 0
    for record in read_bag(path, [topic]):
        if count is not None and printed >= count:
            break
        if message_class is not None:
            text = format_message(deserialize_message(record.data, message_class),
                                  truncate_length=truncate_length)
        else:
            text = '\n'.join(_decoded_lines(record.message, truncate_length)) or '{}'
        out.write(text + '\n---\n')
        printed += 1
    out.flush()
    return EXIT_OK


# The node ----------------------------------------------------------------------------------

class EchoNode(Node):
    """Waits for a publisher of one topic, subscribes with a matching QoS, prints messages."""

    def __init__(self, topic: str, *, count: int | None, out: TextIO,
                 formatter: Callable[[Any], str], verbose: bool = False,
                 name: str | None = None, context: Any = None) -> None:
        """Build the node; the subscription is made once a publisher of ``topic`` shows up.

        ``name`` and ``context`` let several echoes share one process (the graph tests).
        """
        super().__init__(name or f'hexapod_echo_{os.getpid()}', context=context,
                         start_parameter_services=False, enable_rosout=False)
        self.topic = topic
        self.count = count
        self.received = 0
        #: Set when the echo cannot go on (several types on the topic, type not importable).
        self.error: str | None = None
        self._out = out
        self._formatter = formatter
        self._verbose = verbose
        self._subscription = None
        self._graph_timer = self.create_timer(GRAPH_POLL_PERIOD, self._on_graph_timer)

    @property
    def subscribed(self) -> bool:
        """Return whether a publisher was found and the subscription made."""
        return self._subscription is not None

    @property
    def done(self) -> bool:
        """Return whether the requested number of messages has been printed."""
        return self.count is not None and self.received >= self.count

    def _on_graph_timer(self) -> None:
        if self._subscription is not None or self.error is not None:
            return
        types = dict(self.get_topic_names_and_types()).get(self.topic)
        publishers = self.get_publishers_info_by_topic(self.topic)
        if not types or not publishers:
            return
        if len(types) != 1:
            self.error = f'{self.topic} has more than one type: {", ".join(types)}'
            return
        try:
            message_class = import_message_type(types[0])
        except ValueError as error:
            self.error = str(error)
            return
        qos, notes = choose_qos([info.qos_profile for info in publishers])
        for note in notes:
            print(f'hexapod_echo: {self.topic}: {note}', file=sys.stderr)
        if self._verbose:
            print(f'hexapod_echo: subscribing to {self.topic} [{types[0]}] '
                  f'{qos.reliability.name.lower()} {qos.durability.name.lower()} '
                  f'depth {qos.depth}', file=sys.stderr)
        self._subscription = self.create_subscription(
            message_class, self.topic, self._on_message, qos)
        self.destroy_timer(self._graph_timer)

    def _on_message(self, msg: Any) -> None:
        if self.done:
            return
        self.received += 1
        self._out.write(self._formatter(msg) + '\n---\n')
        self._out.flush()


# Command line ------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``hexapod_echo``."""
    parser = argparse.ArgumentParser(
        prog='hexapod_echo',
        description='Print the messages of a ROS topic as YAML, like `ros2 topic echo`.',
        epilog='ROS_AUTOMATIC_DISCOVERY_RANGE defaults to LOCALHOST; set ROS_DOMAIN_ID as for '
               'the nodes you inspect. Without --timeout it waits for a publisher as long as '
               'it takes. Exit status 1 on timeout, 2 on bad arguments or an unreadable bag.')
    parser.add_argument('topic', type=topic_name, help='topic name, e.g. /hexapod/leg_state')
    how_many = parser.add_mutually_exclusive_group()
    how_many.add_argument('--once', action='store_true', help='print one message and exit')
    how_many.add_argument('--count', type=positive_int, metavar='N',
                          help='print N messages and exit')
    parser.add_argument('--timeout', type=positive_float, metavar='S',
                        help='fail unless the topic has a publisher and the requested messages '
                             '(the first one without --once/--count) arrive within S seconds')
    parser.add_argument('--full', action='store_true',
                        help='print whole arrays and strings, never truncate')
    parser.add_argument('--truncate-length', type=positive_int, metavar='N',
                        default=DEFAULT_TRUNCATE_LENGTH,
                        help='array items and string characters shown before "..." '
                             f'(default {DEFAULT_TRUNCATE_LENGTH})')
    parser.add_argument('--bag', metavar='FILE', default=None,
                        help='print the messages recorded on the topic in this MCAP bag '
                             '(e.g. report/walk.mcap) instead of live ones')
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='tell on stderr which type and QoS the subscription uses')
    return parser


def _fail(message: str, code: int = EXIT_FAILURE) -> int:
    print(f'hexapod_echo: {message}', file=sys.stderr)
    return code


def _timeout_message(node: EchoNode, timeout: float) -> str:
    if not node.subscribed:
        return f'timed out after {timeout:g} s: no publisher on {node.topic}'
    wanted = node.count if node.count is not None else 1
    return (f'timed out after {timeout:g} s: received {node.received} of {wanted} '
            f'message{"s" if wanted != 1 else ""} on {node.topic}')


def main(args: list[str] | None = None) -> int:
    """Run ``hexapod_echo``; ``args`` are the command-line arguments without the program."""
    argv = ['hexapod_echo', *(sys.argv[1:] if args is None else args)]
    options = build_parser().parse_args(remove_ros_args(args=argv)[1:])
    topic = options.topic
    count = 1 if options.once else options.count
    limit = None if options.full else options.truncate_length
    if options.bag is not None:
        try:
            return echo_bag(options.bag, topic, count=count, out=sys.stdout,
                            truncate_length=limit)
        except BrokenPipeError:
            return EXIT_OK
    if not os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

    rclpy.init(args=argv)
    node = EchoNode(topic, count=count, out=sys.stdout, verbose=options.verbose,
                    formatter=lambda msg: format_message(msg, truncate_length=limit))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    began = time.monotonic()
    deadline = None if options.timeout is None else began + options.timeout
    notice = deadline is None
    status = EXIT_OK
    try:
        while not node.done:
            if notice and not node.subscribed and time.monotonic() - began > WAIT_NOTICE_AFTER:
                notice = False
                print(f'hexapod_echo: waiting for a publisher of {topic} (none yet; Ctrl-C to '
                      'stop, --timeout S to give up after S seconds)', file=sys.stderr)
            if node.error is not None:
                status = _fail(node.error)
                break
            waiting = node.count is not None or node.received == 0
            if deadline is not None and waiting and time.monotonic() > deadline:
                status = _fail(_timeout_message(node, options.timeout))
                break
            executor.spin_once(timeout_sec=GRAPH_POLL_PERIOD)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # SIGTERM or SIGINT shut the context down from rclpy's signal handler while the
        # executor built its wait set (RCLError): a stop like any other.
        if rclpy.ok():
            raise
    except BrokenPipeError:
        # The reader went away (``hexapod_echo ... | head``): stop quietly.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
