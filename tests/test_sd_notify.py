"""sd_notify over real AF_UNIX datagram sockets: path and abstract addresses, the watchdog."""

import os
import socket
import time

import pytest

from placebot.service.errors import NotifyError
from placebot.service.sd_notify import Notifier, WatchdogPinger, watchdog_period_s


@pytest.fixture
def listener(tmp_path):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    path = str(tmp_path / "notify.sock")
    s.bind(path)
    s.settimeout(2.0)
    yield path, s
    s.close()


def test_notify_sends_one_datagram_of_lines(listener):
    path, s = listener
    n = Notifier(env={"NOTIFY_SOCKET": path})
    assert n.enabled and n.socket_path == path
    assert n.ready("serving placebot/place")
    assert s.recv(4096) == b"READY=1\nSTATUS=serving placebot/place"
    assert n.watchdog() and s.recv(4096) == b"WATCHDOG=1"
    assert n.status("busy") and s.recv(4096) == b"STATUS=busy"
    assert n.stopping() and s.recv(4096) == b"STOPPING=1"
    n.close()


def test_abstract_socket():
    name = f"placebot-test-{os.getpid()}-{time.monotonic_ns()}"
    s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    s.bind(b"\0" + name.encode())
    s.settimeout(2.0)
    try:
        n = Notifier(env={"NOTIFY_SOCKET": "@" + name})
        assert n.notify(READY=1, MAINPID=os.getpid())
        assert s.recv(4096) == f"READY=1\nMAINPID={os.getpid()}".encode()
    finally:
        s.close()


def test_no_socket_is_a_no_op_and_bad_ones_are_errors(tmp_path):
    n = Notifier(env={})
    assert not n.enabled and not n.ready() and not n.watchdog()
    with pytest.raises(
        NotifyError, match=r"NOTIFY_SOCKET 'run/notify' is neither an absolute path nor an abstract socket"
    ):
        Notifier(env={"NOTIFY_SOCKET": "run/notify"})
    with pytest.raises(NotifyError, match="must not hold a newline"):
        Notifier(env={"NOTIFY_SOCKET": str(tmp_path / "x")}).notify(STATUS="a\nREADY=1")
    # a socket nobody listens on: the send fails, is logged, and the daemon goes on
    assert Notifier(env={"NOTIFY_SOCKET": str(tmp_path / "nobody.sock")}).ready() is False


def test_watchdog_period():
    assert watchdog_period_s({}) is None
    assert watchdog_period_s({"WATCHDOG_USEC": "10000000"}) == 5.0
    assert watchdog_period_s({"WATCHDOG_USEC": "10000000", "WATCHDOG_PID": str(os.getpid())}) == 5.0
    assert watchdog_period_s({"WATCHDOG_USEC": "10000000", "WATCHDOG_PID": "1"}, pid=2) is None
    with pytest.raises(NotifyError, match="WATCHDOG_USEC must be a positive integer of microseconds, got 'ten'"):
        watchdog_period_s({"WATCHDOG_USEC": "ten"})
    with pytest.raises(NotifyError, match="got '0'"):
        watchdog_period_s({"WATCHDOG_USEC": "0"})


def test_watchdog_pings_only_while_healthy(listener):
    path, s = listener
    healthy = {"ok": True}
    p = WatchdogPinger(Notifier(env={"NOTIFY_SOCKET": path}), 0.02, lambda: healthy["ok"]).start()
    try:
        assert s.recv(4096) == b"WATCHDOG=1"
        healthy["ok"] = False
        time.sleep(0.05)  # let a ping in flight land, then drain
        s.settimeout(0.01)
        try:
            while True:
                s.recv(4096)
        except TimeoutError:
            pass
        s.settimeout(0.15)
        with pytest.raises(socket.timeout):
            s.recv(4096)  # about 7 periods without a ping
        assert p.skipped >= 3
        healthy["ok"] = True
        s.settimeout(2.0)
        assert s.recv(4096) == b"WATCHDOG=1"
    finally:
        p.stop()
    with pytest.raises(NotifyError, match="watchdog period must be positive"):
        WatchdogPinger(Notifier(env={}), 0.0, lambda: True)
