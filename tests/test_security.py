"""The cell's security with real Zenoh sessions on loopback: mutual TLS with the cell's CA (a
peer with another CA's certificate, or none, cannot connect), user/password authentication,
the generated access control (only the arm node's joint state counts, a client cannot query
the arm, answer ``place`` or use another client's key), shared memory and gossip off, the
listen policy, the ``[security]`` table's errors, ``placebot security init``, and the daemon
answering ``forbidden`` to a client outside the execute set."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
import zenoh
from cryptography import x509
from cryptography.hazmat.primitives.asymmetric import ec
from service_harness import DaemonProcess, free_port

from placebot.io.json_payload import dumps, loads
from placebot.security.certs import init_cell
from placebot.security.config import SecurityConfig
from placebot.security.errors import SecurityError
from placebot.security.zenoh_security import check_listen, request_identity
from placebot.service.config import ZenohSettings, load_config
from placebot.service.errors import ServiceConfigError
from placebot.service.zenoh_session import open_session, zenoh_config

P = "sec"


@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    d = tmp_path_factory.mktemp("cell")
    init_cell(d / "certs", ["arm", "operator", "viewer"])
    init_cell(d / "other", ["viewer"])  # another CA: a stranger with a certificate
    (d / "users").write_text("daemon:d-pw\narm:a-pw\noperator:o-pw\nviewer:v-pw\n")
    (d / "wrong").write_text("viewer:guess\n")
    return d


def _sec(cell: Path, **kw) -> SecurityConfig:
    kw.setdefault("certs_dir", str(cell / "certs"))
    return SecurityConfig(clients=("operator", "viewer"), execute_clients=("operator",), **kw)


def _open(sec: SecurityConfig, identity: str, listen=(), connect=()):
    return open_session(ZenohSettings(listen=tuple(listen), connect=tuple(connect), prefix=P), sec, identity)


def _peers(s) -> int:
    return len(list(s.info.peers_zid()))


class Net:
    """A daemon-side session listening on a tls/ (or tcp/) endpoint, and peers connecting to it."""

    def __init__(self, sec: SecurityConfig, proto: str = "tls") -> None:
        self.endpoint = f"{proto}/127.0.0.1:{free_port()}"
        self.sec = sec
        self.daemon = _open(sec, "daemon", listen=[self.endpoint])
        self.sessions = [self.daemon]

    def peer(self, identity: str, sec: SecurityConfig | None = None):
        s = _open(sec or self.sec, identity, connect=[self.endpoint])
        self.sessions.append(s)
        return s

    def close(self) -> None:
        for s in reversed(self.sessions):
            s.close()


def _wait_peers(s, n: int, timeout_s: float = 10.0) -> int:
    deadline = time.monotonic() + timeout_s
    while _peers(s) < n and time.monotonic() < deadline:
        time.sleep(0.05)
    return _peers(s)


def _answers(s, key: str) -> list[str]:
    return [r.ok.payload.to_string() for r in s.get(key, timeout=1.5) if r.ok is not None]


@pytest.fixture(scope="module")
def tls(cell):
    net = Net(_sec(cell))
    try:
        yield net, net.peer("arm"), net.peer("operator"), net.peer("viewer")
    finally:
        net.close()


def test_peers_with_the_cells_certificates_connect_others_cannot(cell, tls):
    net = tls[0]
    assert _wait_peers(net.daemon, 3) == 3
    stranger = net.peer(
        "viewer", SecurityConfig(certs_dir=str(cell / "other"), clients=("viewer",), execute_clients=())
    )
    plain = zenoh.Config()
    plain.insert_json5("connect/endpoints", json.dumps(["tcp/" + net.endpoint.split("/", 1)[1]]))
    plain.insert_json5("scouting/multicast/enabled", "false")
    anon = zenoh.open(plain)
    try:
        time.sleep(1.0)
        assert _peers(stranger) == 0 and _peers(anon) == 0 and _peers(net.daemon) == 3
    finally:
        anon.close()


def test_only_the_arm_node_publishes_joint_state(tls):
    net, arm, _, viewer = tls
    got: list[str] = []
    sub = net.daemon.declare_subscriber(f"{P}/arm/joint_state", lambda s: got.append(s.payload.to_string()))
    try:
        time.sleep(0.5)
        for _ in range(3):
            arm.put(f"{P}/arm/joint_state", b"arm")
            viewer.put(f"{P}/arm/joint_state", b"viewer")
            viewer.put(f"{P}/arm/trajectory/status", b"viewer")
        time.sleep(0.5)
        assert got == ["arm"] * 3
    finally:
        sub.undeclare()


def test_only_the_daemon_commands_the_arm_and_the_gripper(tls):
    net, arm, operator, viewer = tls
    decls = [
        arm.declare_queryable(k, lambda q: (q.reply(q.key_expr, b"moved"), q.drop()))
        for k in (f"{P}/arm/trajectory", f"{P}/arm/gripper/command")
    ]
    stops: list[bytes] = []
    decls.append(arm.declare_subscriber(f"{P}/arm/stop", lambda s: stops.append(s.payload.to_bytes())))
    try:
        time.sleep(0.5)
        assert _answers(net.daemon, f"{P}/arm/trajectory") == ["moved"]
        assert _answers(net.daemon, f"{P}/arm/gripper/command") == ["moved"]
        for client in (operator, viewer):
            assert _answers(client, f"{P}/arm/trajectory") == []
            assert _answers(client, f"{P}/arm/gripper/command") == []
            client.put(f"{P}/arm/stop", b"x")
        net.daemon.put(f"{P}/arm/stop", b"daemon")
        time.sleep(0.3)
        assert stops == [b"daemon"]
    finally:
        for d in decls:
            d.undeclare()


def test_a_client_asks_on_its_own_key_and_cannot_answer_place(tls):
    net, _, operator, viewer = tls
    seen: list[str] = []

    def serve(q) -> None:
        seen.append(str(q.key_expr))
        q.reply(q.key_expr, b"daemon")
        q.drop()

    decls = [net.daemon.declare_queryable(k, serve) for k in (f"{P}/place", f"{P}/place/by/*")]
    fake = viewer.declare_queryable(f"{P}/place", lambda q: (q.reply(q.key_expr, b"fake"), q.drop()))
    try:
        time.sleep(0.5)
        assert _answers(viewer, f"{P}/place/by/viewer") == ["daemon"]
        assert _answers(viewer, f"{P}/place/by/operator") == []  # impersonation: dropped by the ACL
        assert _answers(operator, f"{P}/place/by/operator") == ["daemon"]
        assert _answers(operator, f"{P}/place") == ["daemon"]  # the viewer's queryable never reaches it
        assert seen == [f"{P}/place/by/viewer", f"{P}/place/by/operator", f"{P}/place"]
        assert request_identity(seen[0], P) == "viewer" and request_identity(seen[2], P) is None
    finally:
        fake.undeclare()
        for d in decls:
            d.undeclare()


def test_user_password_authentication(cell):
    sec = SecurityConfig(users_file=str(cell / "users"), clients=("viewer",), execute_clients=())
    net = Net(sec, proto="tcp")
    try:
        good = net.peer("viewer")
        bad = net.peer(
            "viewer", SecurityConfig(users_file=str(cell / "wrong"), clients=("viewer",), execute_clients=())
        )
        assert _wait_peers(good, 1) == 1
        time.sleep(0.5)
        assert _peers(bad) == 0 and _peers(net.daemon) == 1
    finally:
        net.close()
    with pytest.raises(SecurityError, match=r"has no line for the user 'nobody' \('nobody:PASSWORD'\)"):
        _open(sec, "nobody")


def test_shared_memory_and_gossip_are_off_by_default(cell):
    cfg = zenoh_config(ZenohSettings(prefix=P))
    assert json.loads(cfg.get_json("transport/shared_memory/enabled")) is False
    assert json.loads(cfg.get_json("scouting/gossip/enabled")) is False
    on = zenoh_config(ZenohSettings(prefix=P), SecurityConfig(shared_memory=True, gossip=True))
    assert json.loads(on.get_json("transport/shared_memory/enabled")) is True
    acl = json.loads(zenoh_config(ZenohSettings(prefix=P), _sec(cell)).get_json("access_control"))
    assert acl["enabled"] is True and acl["default_permission"] == "deny"


def test_the_listen_policy(cell):
    sec = _sec(cell)
    assert check_listen(("tcp/127.0.0.1:7447", "tcp/[::1]:7447", "unixsock-stream//tmp/s"), SecurityConfig()) == []
    assert check_listen(("tls/0.0.0.0:7447",), sec) == []
    with pytest.raises(SecurityError, match=r"refusing to listen on \['tcp/0.0.0.0:7447'\] without TLS and access"):
        check_listen(("tcp/0.0.0.0:7447",), sec)
    with pytest.raises(SecurityError, match=r"refusing to listen on \['tls/10.0.0.2:7447'\]"):
        check_listen(("tls/10.0.0.2:7447",), SecurityConfig(certs_dir=str(cell / "certs"), acl=False))
    assert check_listen(("tcp/0.0.0.0:7447",), SecurityConfig(allow_insecure=True)) == ["tcp/0.0.0.0:7447"]


def test_security_table_errors(tmp_path):
    for table, message in (
        ("bogus = 1", "[security] unknown key(s) 'bogus' in [security]; valid keys: 'certs_dir', 'users_file', "),
        ("rate_burst = 0", "[security] SecurityConfig.rate_burst must be an integer in [1, 100000], got 0"),
        ('execute_clients = ["x"]', "security.execute_clients 'x' are not in security.clients 'operator'"),
        ('clients = ["a b"]', "an identity must be a name of letters, digits, '-' and '_' (1-64), got 'a b'"),
        ('acl = "yes"', "[security] SecurityConfig.acl must be true or false, got 'yes'"),
    ):
        path = tmp_path / "placebot.toml"
        path.write_text(f"[security]\n{table}\n")
        with pytest.raises(ServiceConfigError, match="^" + str(path).replace(".", r"\.") + ": ") as info:
            load_config(path)
        assert message in str(info.value), str(info.value)
    path.write_text('[security]\ncerts_dir = "certs"\nrate_limit_per_s = 5\n')
    cfg = load_config(path).security
    assert cfg.certs_dir == str(tmp_path / "certs") and cfg.rate_limit_per_s == 5.0


def test_security_init_writes_a_ca_and_node_certificates(tmp_path, capsys):
    from placebot.cli.main import main

    out = tmp_path / "certs"
    assert main(["security", "init", "--out", str(out), "--node", "arm", "--host", "robot.local"]) == 0
    printed = capsys.readouterr().out.split("\n")
    assert printed[:3] == [str(out / "ca.pem"), str(out / "daemon.pem"), str(out / "arm.pem")]
    ca = x509.load_pem_x509_certificate((out / "ca.pem").read_bytes())
    for name in ("daemon", "arm"):
        cert = x509.load_pem_x509_certificate((out / f"{name}.pem").read_bytes())
        assert cert.subject.get_attributes_for_oid(x509.NameOID.COMMON_NAME)[0].value == name
        cert.verify_directly_issued_by(ca)
        san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
        assert "robot.local" in san.get_values_for_type(x509.DNSName)
        assert (out / f"{name}.key").stat().st_mode & 0o777 == 0o600
    assert isinstance(ca.public_key(), ec.EllipticCurvePublicKey)
    main(["security", "init", "--out", str(out), "--node", "viewer"])  # the same CA signs a new node
    x509.load_pem_x509_certificate((out / "viewer.pem").read_bytes()).verify_directly_issued_by(ca)
    with pytest.raises(SecurityError, match=r"the certificate file .*nobody\.pem is missing: run `placebot security"):
        _open(SecurityConfig(certs_dir=str(out), clients=("nobody",), execute_clients=()), "nobody")


# --- the daemon -----------------------------------------------------------------------------------
def _ask(session, key: str, request: dict, timeout_s: float = 30.0) -> list[dict]:
    return [loads(r.ok.payload.to_bytes()) for r in session.get(key, payload=dumps(request), timeout=timeout_s) if r.ok]


@pytest.mark.slow
def test_the_daemon_with_security(cell, tmp_path):
    """A real daemon on a tls/ endpoint: a viewer gets ``forbidden`` for an execute, and a
    plan-only request works; an operator's execute passes the check (and finds no arm); a
    stranger gets nothing; listening on 0.0.0.0 over tcp is refused at start-up."""
    port = free_port()
    cfg = tmp_path / "placebot.toml"
    certs = cell / "certs"
    cfg.write_text(
        f'[zenoh]\nlisten = ["tls/127.0.0.1:{port}"]\nprefix = "{P}"\n'
        f'[security]\ncerts_dir = "{certs}"\nclients = ["operator", "viewer"]\nexecute_clients = ["operator"]\n'
        "rate_limit_per_s = 2\nrate_burst = 3\n"
    )
    daemon = DaemonProcess(tmp_path, cfg)
    sec = _sec(cell)
    ep = [f"tls/127.0.0.1:{port}"]
    try:
        daemon.wait_for("READY=1", 120.0)
        viewer, operator = _open(sec, "viewer", connect=ep), _open(sec, "operator", connect=ep)
        req = {"request_id": "x", "object": "plate", "area": "rack-1", "execute": True}
        (r,) = _ask(viewer, f"{P}/place/by/viewer", req)
        assert r["error"]["code"] == "forbidden" and r["request_id"] == "x"
        assert r["error"]["message"].startswith("client 'viewer' may not execute: only ['operator'] may")
        (r,) = _ask(viewer, f"{P}/place", req)
        assert r["error"]["code"] == "forbidden" and "an unnamed client may not execute" in r["error"]["message"]
        (r,) = _ask(operator, f"{P}/place/by/operator", req)
        assert r["error"]["code"] == "no_arm"  # allowed; the daemon has no arm configured
        assert _ask(viewer, f"{P}/place/by/operator", req, 2.0) == []  # impersonation never reaches the daemon
        codes = [_ask(viewer, f"{P}/place/by/viewer", {"object": "?"})[0]["error"]["code"] for _ in range(6)]
        assert codes[0] == "unknown_object" and "rate_limited" in codes, codes  # 3 at once, 2 per second
        other = SecurityConfig(certs_dir=str(cell / "other"), clients=("viewer",), execute_clients=())
        stranger = _open(other, "viewer", connect=ep)
        assert _ask(stranger, f"{P}/place/by/viewer", req, 2.0) == []  # its TLS handshake fails
        stranger.close()
        viewer.close()
        operator.close()
    finally:
        assert daemon.stop() == 0, daemon.output()
    bad = tmp_path / "open.toml"
    bad.write_text(f'[zenoh]\nlisten = ["tcp/0.0.0.0:{free_port()}"]\nprefix = "{P}"\n')
    (tmp_path / "d2").mkdir()
    d2 = DaemonProcess(tmp_path / "d2", bad)
    with pytest.raises(AssertionError, match="exited with"):
        d2.wait_for("READY=1", 120.0)
    out = d2.output()
    d2.stop()
    assert "refusing to listen on ['tcp/0.0.0.0:" in out, out
