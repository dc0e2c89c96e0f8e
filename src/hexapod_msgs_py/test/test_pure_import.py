"""The pure layer imports, and works, with rclpy unavailable (as in a core-only install)."""

import subprocess
import sys
import textwrap

SHIM = textwrap.dedent("""
    import sys
    sys.modules['rclpy'] = None  # any `import rclpy` now raises ImportError
    """)


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-c', SHIM + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=120)


def test_legs_domain_names_validation_import_without_rclpy() -> None:
    result = _run("""
        import hexapod_msgs_py.legs, hexapod_msgs_py.domain, hexapod_msgs_py.names
        import hexapod_msgs_py.validation as v
        from hexapod_msgs_py.domain import LegState
        state = v.validate_leg_state(LegState(step=1, stamp_ns=2, p=[0.1] * 6, r=[0.5] * 6))
        assert state.r == (0.5,) * 6
        try:
            v.check_unit_interval('r[0] (R1)', 2.0)
        except ValueError as error:
            assert 'r[0] (R1)' in str(error)
        else:
            raise AssertionError('not refused')
        # The pure layer pulls in no ROS message package either.
        loaded = [m for m in sys.modules if m.endswith('_msgs') or m.startswith('rosidl')]
        assert not loaded, loaded
        print('pure ok')
        """)
    assert result.returncode == 0, result.stderr
    assert 'pure ok' in result.stdout


def test_qos_module_imports_without_rclpy_and_fails_only_when_called() -> None:
    result = _run("""
        import hexapod_msgs_py.qos as qos
        try:
            qos.latched_qos()
        except ImportError:
            print('lazy ok')
        """)
    assert result.returncode == 0, result.stderr
    assert 'lazy ok' in result.stdout


def test_conversions_need_message_packages_but_no_rclpy() -> None:
    result = _run("""
        from hexapod_msgs_py.conversions import leg_state_from_msg, leg_state_to_msg
        from hexapod_msgs_py.domain import LegState
        state = LegState(step=1, stamp_ns=2, p=(0.1,) * 6, r=(0.5,) * 6)
        assert leg_state_from_msg(leg_state_to_msg(state)) == state
        print('messages ok')
        """)
    assert result.returncode == 0, result.stderr
    assert 'messages ok' in result.stdout


def test_schemas_and_bag_writing_need_no_rclpy(tmp_path) -> None:
    result = _run(f"""
        from hexapod_msgs_py.bag import BagWriter, bag_topics
        from hexapod_msgs_py.schemas import message_definition
        assert 'MSG: geometry_msgs/Transform' in message_definition('tf2_msgs/msg/TFMessage')
        with BagWriter({str(tmp_path / 'x.mcap')!r}) as bag:
            bag.add_topic('/tf', 'tf2_msgs/msg/TFMessage')
            bag.write_dict('/tf', {{'transforms': []}}, log_time_ns=1)
        assert bag_topics({str(tmp_path / 'x.mcap')!r}) == {{'/tf': ('tf2_msgs/msg/TFMessage', 1)}}
        assert not [m for m in sys.modules if m.endswith('_msgs') and sys.modules[m]]
        print('bag ok')
        """)
    assert result.returncode == 0, result.stderr
    assert 'bag ok' in result.stdout
