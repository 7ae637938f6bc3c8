# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for sun_sensor_ros.launching: start, match, stop, escalate."""

import sys
import textwrap
import time

import pytest

from sun_sensor_ros.launching import find_executable, Launcher, reserve_domain_id

TALKER = textwrap.dedent("""
    import sys
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String

    def main():
        rclpy.init(args=sys.argv)
        node = rclpy.create_node('talker')
        pub = node.create_publisher(String, 'chatter', 10)
        node.declare_parameter('greeting', 'hello')
        text = node.get_parameter('greeting').value
        node.create_timer(0.05, lambda: pub.publish(String(data=text)))
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
            rclpy.try_shutdown()

    main()
""")

STUBBORN = textwrap.dedent("""
    import signal, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    print('ignoring signals', flush=True)
    while True:
        time.sleep(0.1)
""")


def _script(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return path


def test_domain_ids_are_unique_while_held():
    a = reserve_domain_id()
    b = reserve_domain_id(preferred=a.domain_id)
    try:
        assert a.domain_id != b.domain_id
    finally:
        a.release()
        b.release()
    c = reserve_domain_id(preferred=a.domain_id)
    assert c.domain_id == a.domain_id  # released ids can be taken again
    c.release()


def test_find_executable_names_missing():
    with pytest.raises(FileNotFoundError, match='no_such_sun_sensor_exe'):
        find_executable('no_such_sun_sensor_exe')
    assert find_executable(sys.executable) == [sys.executable]


def test_start_match_receive_and_sigint_exit_zero(tmp_path):
    from std_msgs.msg import String
    import rclpy
    talker = _script(tmp_path, 'talker.py', TALKER)
    with Launcher(stop_timeout_s=5.0) as launcher:
        proc = launcher.start(sys.executable, name='talker', args=[str(talker)],
                              namespace='ns1', params={'greeting': 'hi there'},
                              remaps={'chatter': 'speech'})
        assert '--ros-args' in proc.argv
        assert proc.argv[proc.argv.index('--ros-args'):].count('-r') == 2
        launcher.wait_for_topics(publishers=['/ns1/speech'], timeout_s=20.0)
        ctx = launcher.context()
        node = rclpy.create_node('listener', context=ctx)
        got = []
        node.create_subscription(String, '/ns1/speech', lambda m: got.append(m.data), 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        deadline = time.monotonic() + 10.0
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        node.destroy_node()
        assert got and got[0] == 'hi there'
        codes = launcher.stop()
        assert codes == {'talker': 0}, proc.output()
        assert proc.stopped_with == 'SIGINT' and not proc.notes


def test_escalates_to_sigkill_and_says_so(tmp_path, capsys):
    stubborn = _script(tmp_path, 'stubborn.py', STUBBORN)
    with Launcher(stop_timeout_s=0.5) as launcher:
        proc = launcher.start(sys.executable, name='stubborn', args=[str(stubborn)])
        deadline = time.monotonic() + 10.0
        while 'ignoring' not in proc.output() and time.monotonic() < deadline:
            time.sleep(0.05)
        codes = launcher.stop()
    assert codes['stubborn'] == -9
    assert proc.stopped_with == 'SIGKILL'
    assert any('SIGTERM' in n for n in proc.notes) and any('SIGKILL' in n for n in proc.notes)
    assert 'sending SIGKILL' in capsys.readouterr().err


def test_wait_reports_a_dead_process(tmp_path):
    dead = _script(tmp_path, 'dead.py', 'import sys\nprint("bad parameter x")\nsys.exit(3)\n')
    with Launcher() as launcher:
        launcher.start(sys.executable, name='dead', args=[str(dead)])
        with pytest.raises(RuntimeError, match=r"'dead' exited with code 3[\s\S]*bad parameter"):
            launcher.wait_for_topics(publishers=['/never'], timeout_s=10.0)


def test_wait_times_out_naming_topic():
    with Launcher() as launcher:
        with pytest.raises(TimeoutError, match='/nobody/here'):
            launcher.wait_for_topics(subscribers=['/nobody/here'], timeout_s=0.3)
