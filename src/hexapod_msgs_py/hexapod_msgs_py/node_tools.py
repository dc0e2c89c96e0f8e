"""Small helpers every node of the workspace uses: typed parameters and the Jazzy ``main``.

Parameters are declared once, in the node's ``__init__``, from a table of
:class:`Param` (name, typed default, description, optional range and validator); values are
validated in an ``add_on_set_parameters_callback`` so a bad ``ros2 param set`` is refused
with a reason and the node keeps its old value.
"""

from __future__ import annotations

import contextlib
import ctypes
from dataclasses import dataclass
import fcntl
import os
from pathlib import Path
import signal
import sys
import tempfile
import threading
from typing import Any, Callable, Iterator, Sequence


def default_discovery_environment(env: dict[str, str] | None = None) -> dict[str, str]:
    """Return ``env`` (default: os.environ) with localhost-only discovery unless already chosen.

    An empty ``ROS_AUTOMATIC_DISCOVERY_RANGE`` counts as unset, as in ``hexapod_echo`` (rmw
    itself treats an empty value as the default, which is not localhost-only).
    """
    target = os.environ if env is None else env
    if not target.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip():
        target['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return target


#: prctl option of <linux/prctl.h>: the signal a process gets when its parent dies.
PR_SET_PDEATHSIG = 1
#: What a node gets when the process that started it dies: rclpy shuts down cleanly on it.
PARENT_DEATH_SIGNAL = signal.SIGTERM


def _resolve_prctl() -> Callable[..., int] | None:
    """Return libc's prctl, looked up now: a child after fork must not load libraries."""
    if not sys.platform.startswith('linux'):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                      ctypes.c_ulong]
    prctl.restype = ctypes.c_int
    return prctl


_PRCTL = _resolve_prctl()


def die_with_parent_supported() -> bool:
    """Return whether this platform can signal a process when its parent dies (Linux)."""
    return _PRCTL is not None


def die_with_parent(parent: int | None = None) -> bool:
    """Ask the kernel for SIGTERM when this process's parent dies; return whether it could.

    ``parent`` is the parent's pid as seen before the request (default: now); when the
    parent is already gone (the process was re-parented), the signal is sent at once, since
    the kernel would never send it.  Every node main calls this, whoever started it
    (``hexapod_launch``, ``ros2 launch``, ``ros2 run``), so no node outlives its launcher.
    """
    if _PRCTL is None:
        return False
    parent = os.getppid() if parent is None else parent
    if _PRCTL(PR_SET_PDEATHSIG, int(PARENT_DEATH_SIGNAL), 0, 0, 0) != 0:
        return False
    if os.getppid() != parent:
        os.kill(os.getpid(), PARENT_DEATH_SIGNAL)
    return True


#: The ROS domain ids :func:`claim_domain_id` hands out.
DOMAIN_MIN: int = 1
DOMAIN_MAX: int = 101


@dataclass
class DomainLease:
    """A ROS domain id held by this process, with its lock file, until :meth:`release`."""

    domain_id: int
    fd: int

    def release(self) -> None:
        """Give the domain id back."""
        if self.fd >= 0:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = -1


def claim_domain_id(start: int) -> DomainLease:
    """Return the first free ROS domain id from ``start`` on (modulo 1..101), locked.

    The lock files (one per id in the temporary folder) keep the tests and the benchmarks
    that run at the same time on this machine in different domains.
    """
    span = DOMAIN_MAX - DOMAIN_MIN + 1
    for step in range(span):
        domain_id = DOMAIN_MIN + (start + step) % span
        path = Path(tempfile.gettempdir()) / f'hexapod-ros-domain-{domain_id}.lock'
        fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        return DomainLease(domain_id, fd)
    raise RuntimeError(f'every ROS domain id in {DOMAIN_MIN}..{DOMAIN_MAX} is taken')


@dataclass(frozen=True)
class Param:
    """One declared parameter of a node."""

    name: str
    default: Any
    description: str
    #: Inclusive numeric range, or None.
    minimum: float | None = None
    maximum: float | None = None
    #: Allowed values for a string parameter, or None.
    choices: tuple[str, ...] | None = None
    read_only: bool = False

    def check(self, value: Any) -> str:
        """Return '' if ``value`` is acceptable, else the reason it is not."""
        if isinstance(self.default, bool) != isinstance(value, bool):
            return f'{self.name}: expected {type(self.default).__name__}, got {value!r}'
        if (isinstance(self.default, float) and isinstance(value, int)
                and not isinstance(value, bool)):
            value = float(value)
        if not isinstance(value, type(self.default)):
            return f'{self.name}: expected {type(self.default).__name__}, got {value!r}'
        if isinstance(value, float) and value != value:
            return f'{self.name}: NaN is not allowed'
        if self.minimum is not None and value < self.minimum:
            return f'{self.name}: {value!r} is below the minimum {self.minimum}'
        if self.maximum is not None and value > self.maximum:
            return f'{self.name}: {value!r} is above the maximum {self.maximum}'
        if self.choices is not None and value not in self.choices:
            return f'{self.name}: {value!r} is not one of {", ".join(self.choices)}'
        return ''


def declare_params(node: Any, params: Sequence[Param],
                   on_change: Callable[[dict[str, Any]], str] | None = None) -> None:
    """Declare ``params`` on ``node`` with descriptors and validate every later change.

    ``on_change`` receives the accepted new values by name and may return a reason to refuse
    them (for checks across parameters); it is where a node applies run-time changes.
    """
    from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                    SetParametersResult)
    from rclpy.exceptions import InvalidParameterValueException

    by_name = {p.name: p for p in params}
    for p in params:
        descriptor = ParameterDescriptor(description=p.description, read_only=p.read_only)
        if p.choices:
            descriptor.additional_constraints = 'one of: ' + ', '.join(p.choices)
        if isinstance(p.default, float) and (p.minimum is not None or p.maximum is not None):
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(p.minimum if p.minimum is not None else -1e300),
                to_value=float(p.maximum if p.maximum is not None else 1e300))]
        elif isinstance(p.default, int) and not isinstance(p.default, bool) and (
                p.minimum is not None or p.maximum is not None):
            descriptor.integer_range = [IntegerRange(
                from_value=int(p.minimum if p.minimum is not None else -2**62),
                to_value=int(p.maximum if p.maximum is not None else 2**62), step=0)]
        try:
            node.declare_parameter(p.name, p.default, descriptor)
        except InvalidParameterValueException as error:
            # rclpy checks the declared range itself: say why in this module's words.
            override = getattr(node, '_parameter_overrides', {}).get(p.name)
            reason = p.check(override.value) if override is not None else ''
            raise StartupError(f'parameter {reason or f"{p.name}: {error}"}') from None
        reason = p.check(node.get_parameter(p.name).value)
        if reason:
            raise ValueError(f'parameter {reason}')

    def validate(changes: list) -> SetParametersResult:
        accepted = {}
        for change in changes:
            spec = by_name.get(change.name)
            if spec is None:
                continue
            reason = spec.check(change.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            accepted[change.name] = float(change.value) if isinstance(spec.default, float) \
                else change.value
        if on_change is not None and accepted:
            reason = on_change(accepted)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(validate)


def param_values(node: Any, params: Sequence[Param]) -> dict[str, Any]:
    """Return the current values of ``params`` by name."""
    return {p.name: node.get_parameter(p.name).value for p in params}


def node_help(name: str, description: str, params: Sequence[Param]) -> str:
    """Return the ``--help`` text of a node: what it does and its parameters."""
    lines = [f'usage: {name} [--ros-args --params-file FILE -p NAME:=VALUE ...]', '',
             description.strip(), '', 'parameters:']
    for p in params:
        bounds = ''
        if p.minimum is not None or p.maximum is not None:
            bounds = f' [{p.minimum if p.minimum is not None else ""}..' \
                     f'{p.maximum if p.maximum is not None else ""}]'
        if p.choices:
            bounds = f' ({"|".join(p.choices)})'
        lines.append(f'  {p.name} ({type(p.default).__name__}, default {p.default!r}){bounds}: '
                     f'{p.description}')
    return '\n'.join(lines)


#: ``log(level, text)``, level one of 'debug', 'info', 'warning', 'error': how a core object
#: (no rclpy) logs; its node passes a callable that ends in :func:`log_at`.
LogFn = Callable[[str, str], None]


def no_log(level: str, text: str) -> None:
    """Drop a log line (the default ``log`` of a core object used without a node)."""


def log_at(logger: Any, level: str, text: str) -> None:
    """Log ``text`` at ``level`` ('error', 'warning', 'info' or 'debug') on an rclpy logger.

    rclpy ties one severity to each calling line and raises when a line logs at two, so a
    core object's ``log(level, text)`` callback must not end in ``getattr(logger, level)``:
    each level gets its own call here.
    """
    if level == 'error':
        logger.error(text)
    elif level == 'warning':
        logger.warning(text)
    elif level == 'info':
        logger.info(text)
    else:
        logger.debug(text)


class StartupError(ValueError):
    """A node cannot start: the message names the parameter (or file) and the reason."""


@contextlib.contextmanager
def startup_parameter(name: str) -> Iterator[None]:
    """Name the parameter ``name`` in any ValueError/OSError raised while a node starts up."""
    try:
        yield
    except StartupError:
        raise
    except (ValueError, OSError) as error:
        raise StartupError(f'parameter {name}: {error}') from None


#: The signals a node's shutdown must not be cut short by (double Ctrl-C, ros2 launch).
SHUTDOWN_SIGNALS = tuple(getattr(signal, name) for name in ('SIGINT', 'SIGTERM', 'SIGHUP')
                         if hasattr(signal, name))


def hold_signals() -> Callable[[], None]:
    """Ignore SIGINT, SIGTERM and SIGHUP from now on; return the function that restores them.

    Shutdown (above all a table save) then completes whole: a second Ctrl-C, or ros2 launch
    forwarding SIGINT after the terminal did, no longer raises KeyboardInterrupt halfway
    through it.  Only the main thread may change signal handlers; elsewhere this does nothing.
    The restore puts back handlers installed from Python only: one installed outside Python
    (rclpy's, gone after ``try_shutdown``) stays ignored, since restoring the default there
    would let a late signal kill the ending process (exit -2 instead of 0).
    """
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    saved = {sig: signal.signal(sig, signal.SIG_IGN) for sig in SHUTDOWN_SIGNALS}

    def restore() -> None:
        for sig, handler in saved.items():
            if handler is not None:
                signal.signal(sig, handler)
    return restore


def latched_inputs_line(subscriptions: Sequence[tuple[str, Any]]) -> str:
    """Return the INFO line naming the transient-local inputs of ``(topic, QoSProfile)``s.

    '' when there is none.  A default-QoS ``ros2 topic pub`` (volatile) never matches such
    a subscription and waits without a hint, so each node says once what to give.
    """
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    latched = sorted({topic for topic, qos in subscriptions
                      if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL})
    if not latched:
        return ''
    reliable = all(qos.reliability == ReliabilityPolicy.RELIABLE
                   for topic, qos in subscriptions if topic in latched)
    options = '--qos-durability transient_local' + (
        ' --qos-reliability reliable' if reliable else '')
    return (f'subscribes transient local{", reliable" if reliable else ""} to '
            f'{", ".join(latched)}: a publisher must offer that (ros2 topic pub {options})')


def log_latched_inputs(node: Any) -> None:
    """Log once at INFO which inputs of ``node`` are subscribed transient local (and how)."""
    line = latched_inputs_line([(sub.topic_name, sub.qos_profile)
                                for sub in getattr(node, 'subscriptions', ())])
    if line:
        node.get_logger().info(line)


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None, *,
             name: str = '', description: str = '', params: Sequence[Param] = ()) -> int:
    """Run a node the Jazzy way: init, spin until Ctrl-C or shutdown, destroy, try_shutdown.

    ``-h``/``--help`` before any ``--ros-args`` prints the node's description and parameters
    and returns without starting ROS.  A node that cannot be built from its parameters
    (ValueError, OSError or an rclpy parameter exception from its constructor) logs one FATAL
    line with the reason and returns 1.  SIGINT or SIGTERM ends the spin; the shutdown that
    follows (the node's ``close``, ``destroy_node``, ``try_shutdown``) ignores further
    signals, and the exit code is 0.  The node asks for SIGTERM when its parent dies
    (:func:`die_with_parent`), so it never outlives the launcher that started it.
    """
    parent = os.getppid()
    argv = list(sys.argv[1:] if args is None else args)
    own = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    if '-h' in own or '--help' in own:
        print(node_help(name or 'node', description, params))
        return 0
    import rclpy
    from rclpy.exceptions import InvalidParameterValueException, ParameterException
    from rclpy.executors import ExternalShutdownException

    die_with_parent(parent)
    default_discovery_environment()
    rclpy.init(args=None if args is None else ['node', *argv])
    node = None
    code = 0
    restore = None
    try:
        try:
            node = factory()
        except (ValueError, OSError, ParameterException) as error:
            # ParameterException: rclpy refused a value outside the declared range or type.
            restore = hold_signals()
            reason = ' '.join(str(error).split()) or type(error).__name__
            if isinstance(error, InvalidParameterValueException):
                # rclpy's range check names the parameter only at the end of its message.
                named = error.args[0].rsplit(': ', 1)[-1]
                reason = f'parameter {named}: {reason}'
            rclpy.logging.get_logger(name or 'node').fatal(f'cannot start: {reason}')
            code = 1
        else:
            log_latched_inputs(node)
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # SIGINT shuts the context down from rclpy's signal handler thread; a spin that races
        # it fails with a RuntimeError (RCLError: cannot build the wait set) instead.
        if rclpy.ok():
            raise
    finally:
        restore = restore or hold_signals()
        try:
            if node is not None:
                close = getattr(node, 'close', None)
                if callable(close):
                    close()
                node.destroy_node()
            rclpy.try_shutdown()
        finally:
            # try_shutdown put rclpy's predecessors back (SIG_DFL for SIGTERM): hold again.
            hold_signals()
            restore()
    return code
