"""The cell's certificates: a CA of its own and one certificate per node, signed by it
(``placebot security init --out DIR``), made with the ``cryptography`` library.

``DIR/ca.pem`` is the CA's certificate, ``DIR/ca.key`` its key (keep it off the robot once the
nodes have theirs), and ``DIR/NAME.pem`` / ``DIR/NAME.key`` each node's certificate and key:
common name NAME (the identity the access control matches), usable as a TLS server and
client, with the DNS names NAME and ``localhost``, the addresses 127.0.0.1 and ::1 and any
``hosts`` given. Keys are ECDSA P-256, written 0600; every file is written atomically.
"""

from __future__ import annotations

import datetime as dt
import ipaddress
from collections.abc import Iterable
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from placebot.io.atomic import write_bytes_atomic
from placebot.security.config import DAEMON_IDENTITY, check_identity
from placebot.security.errors import SecurityError

CA_NAME = "ca"
VALID_DAYS = 3650


def cert_paths(certs_dir: Path, name: str) -> tuple[Path, Path, Path]:
    """(CA certificate, NAME's certificate, NAME's key) in ``certs_dir``; :class:`SecurityError`
    naming the first that is missing."""
    paths = (certs_dir / f"{CA_NAME}.pem", certs_dir / f"{name}.pem", certs_dir / f"{name}.key")
    for p in paths:
        if not p.is_file():
            raise SecurityError(
                f"the certificate file {p} is missing: run `placebot security init --out {certs_dir}` "
                f"(with --node {name} if it is not a default node)"
            )
    return paths


def _key() -> ec.EllipticCurvePrivateKey:
    return ec.generate_private_key(ec.SECP256R1())


def _key_pem(key: ec.EllipticCurvePrivateKey) -> bytes:
    return key.private_bytes(
        serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
    )


def _write_key(path: Path, key: ec.EllipticCurvePrivateKey) -> None:
    write_bytes_atomic(path, _key_pem(key))
    path.chmod(0o600)


def _name(cn: str) -> x509.Name:
    return x509.Name(
        [x509.NameAttribute(NameOID.ORGANIZATION_NAME, "placebot cell"), x509.NameAttribute(NameOID.COMMON_NAME, cn)]
    )


def _san(name: str, hosts: Iterable[str]) -> x509.SubjectAlternativeName:
    entries: list[x509.GeneralName] = []
    for h in (name, "localhost", "127.0.0.1", "::1", *hosts):
        try:
            entries.append(x509.IPAddress(ipaddress.ip_address(h)))
        except ValueError:
            entries.append(x509.DNSName(h))
    return x509.SubjectAlternativeName(list(dict.fromkeys(entries)))


def make_ca(out: Path, now: dt.datetime) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    key = _key()
    cert = (
        x509.CertificateBuilder()
        .subject_name(_name("placebot cell CA"))
        .issuer_name(_name("placebot cell CA"))
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=VALID_DAYS))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(
            x509.KeyUsage(False, False, False, False, False, True, True, False, False), critical=True
        )  # key_cert_sign, crl_sign
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
        .sign(key, hashes.SHA256())
    )
    write_bytes_atomic(out / f"{CA_NAME}.pem", cert.public_bytes(serialization.Encoding.PEM))
    _write_key(out / f"{CA_NAME}.key", key)
    return cert, key


def make_node_cert(
    out: Path,
    name: str,
    ca_cert: x509.Certificate,
    ca_key: ec.EllipticCurvePrivateKey,
    now: dt.datetime,
    hosts: Iterable[str] = (),
) -> Path:
    """Write ``NAME.pem`` and ``NAME.key`` signed by the CA; the certificate's path."""
    key = _key()
    cert = (
        x509.CertificateBuilder()
        .subject_name(_name(name))
        .issuer_name(ca_cert.subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=VALID_DAYS))
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(
            x509.KeyUsage(True, False, True, False, False, False, False, False, False), critical=True
        )  # digital_signature, key_encipherment
        .add_extension(
            x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False
        )
        .add_extension(_san(name, hosts), critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    path = out / f"{name}.pem"
    write_bytes_atomic(path, cert.public_bytes(serialization.Encoding.PEM))
    _write_key(out / f"{name}.key", key)
    return path


def load_ca(out: Path) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    try:
        cert = x509.load_pem_x509_certificate((out / f"{CA_NAME}.pem").read_bytes())
        key = serialization.load_pem_private_key((out / f"{CA_NAME}.key").read_bytes(), password=None)
    except (OSError, ValueError) as exc:
        raise SecurityError(f"cannot read the cell CA in {out}: {exc}") from exc
    if not isinstance(key, ec.EllipticCurvePrivateKey):
        raise SecurityError(f"the cell CA key in {out} is not an EC key")
    return cert, key


def init_cell(out: Path, nodes: Iterable[str], hosts: Iterable[str] = (), now: dt.datetime | None = None) -> list[Path]:
    """Create ``out`` with a new CA (or use the one there) and a certificate per node; the
    files written, the CA first when it was made."""
    names = [check_identity(n, "a node name") for n in nodes]
    if DAEMON_IDENTITY not in names:
        names.insert(0, DAEMON_IDENTITY)
    now = now or dt.datetime.now(dt.UTC)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    if (out / f"{CA_NAME}.pem").is_file():
        ca_cert, ca_key = load_ca(out)
    else:
        ca_cert, ca_key = make_ca(out, now)
        written.append(out / f"{CA_NAME}.pem")
    hosts = tuple(hosts)
    for n in dict.fromkeys(names):
        written.append(make_node_cert(out, n, ca_cert, ca_key, now, hosts))
    return written
