"""Who may connect: anonymous only on loopback, else Basic256Sha256 Sign&Encrypt and users.

A server bound to any address other than loopback (127.0.0.0/8, ::1, localhost) refuses to
start unless it has a certificate (``--cert DIR``, made by ``--make-cert DIR``) and a users file
(``--users FILE``, lines written by ``--add-user``): only the Basic256Sha256 SignAndEncrypt
endpoint is then offered and only user-name logins are accepted; ``--trust DIR`` further limits
the channel to the client certificates in DIR. Passwords are stored as salted
PBKDF2-SHA256 hashes, never in clear.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import os
import secrets
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from asyncua.crypto.permission_rules import User, UserRole

from actgen.errors import InputError

CERT_FILE = "server-cert.der"
KEY_FILE = "server-key.pem"
APP_URI = "urn:actgen:opcua-server"
PBKDF2_ROUNDS = 200_000


@dataclass(frozen=True)
class Endpoint:
    url: str
    host: str
    port: int

    @property
    def loopback(self) -> bool:
        return is_loopback(self.host)

    def check_free(self) -> None:
        """Bind the port and release it at once, as the server will bind it (SO_REUSEADDR, as
        asyncio's ``create_server``): a port in use or not ours is refused (``OSError``) before the
        cell (a pybullet world, a robot's link) and the address space are built."""
        found = socket.getaddrinfo(self.host, self.port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        for family, kind, proto, _, address in found:
            with socket.socket(family, kind, proto) as probe:
                probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                probe.bind(address)


def parse_endpoint(url: str) -> Endpoint:
    """``opc.tcp://HOST:PORT[/path]``; anything else is an input error."""
    parts = urlsplit(url)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != "opc.tcp" or not parts.hostname or port is None:
        raise InputError(f"--endpoint {url!r}: expected opc.tcp://HOST:PORT, e.g. opc.tcp://127.0.0.1:4840")
    return Endpoint(url, parts.hostname, port)


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a name: it may resolve to anything, so it is not loopback


def make_cert(folder: str | Path, host: str | None = None) -> list[Path]:
    """A self-signed server certificate (DER) and its private key (PEM, mode 0600) in ``folder``."""
    from asyncua.crypto.cert_gen import (
        dump_private_key_as_pem,
        generate_private_key,
        generate_self_signed_app_certificate,
    )
    from cryptography import x509
    from cryptography.hazmat.primitives.serialization import Encoding
    from cryptography.x509.oid import ExtendedKeyUsageOID

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    cert_path, key_path = folder / CERT_FILE, folder / KEY_FILE
    for path in (cert_path, key_path):
        if path.exists():
            raise InputError(f"{path}: exists; remove it to make a new certificate")
    host = host or socket.gethostname()
    names: list[Any] = [x509.UniformResourceIdentifier(APP_URI), x509.DNSName(host)]
    key = generate_private_key()
    cert = generate_self_signed_app_certificate(
        key,
        "actgen OPC UA server",
        {"organizationName": "actgen"},
        names,
        [ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH],
        days=365,
    )
    descriptor = os.open(key_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "wb") as handle:
        handle.write(dump_private_key_as_pem(key))
    cert_path.write_bytes(cert.public_bytes(Encoding.DER))
    return [cert_path, key_path]


def cert_files(folder: str | Path) -> tuple[Path, Path]:
    folder = Path(folder)
    cert_path, key_path = folder / CERT_FILE, folder / KEY_FILE
    for path in (cert_path, key_path):
        if not path.is_file():
            raise InputError(f"--cert {folder}: no {path.name} (make one with actgen serve opcua --make-cert {folder})")
    return cert_path, key_path


def hash_password(password: str, salt: bytes | None = None) -> str:
    salt = salt or secrets.token_bytes(16)
    digest = hashlib.pbkdf2_hmac("sha256", password.encode(), salt, PBKDF2_ROUNDS)
    return f"pbkdf2-sha256:{salt.hex()}:{digest.hex()}"


def add_user(path: str | Path, name: str, password: str) -> None:
    """Append (or replace) a user in a users file, created with mode 0600."""
    if not name or ":" in name or any(c.isspace() for c in name):
        raise InputError(f"--add-user {name!r}: a user name has no ':' and no spaces")
    if len(password) < 8:
        raise InputError("the password must have at least 8 characters")
    path = Path(path)
    users = read_users(path) if path.exists() else {}
    users[name] = hash_password(password)
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(descriptor, "w", encoding="utf-8") as handle:
        handle.writelines(f"{user}:{stored}\n" for user, stored in sorted(users.items()))


def read_users(path: str | Path) -> dict[str, str]:
    users: dict[str, str] = {}
    for number, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        name, _, stored = line.partition(":")
        if not stored.startswith("pbkdf2-sha256:") or stored.count(":") != 2:
            raise InputError(f"{path}:{number}: expected NAME:pbkdf2-sha256:SALT:HASH (write users with --add-user)")
        users[name] = stored
    if not users:
        raise InputError(f"{path}: no users (add one with actgen serve opcua --add-user {path} NAME)")
    return users


async def trusted_clients(folder: str | Path) -> Any:
    """A validator that admits only client certificates found in ``folder`` (time, URI, key
    usage checked too): ``--trust DIR``."""
    from asyncua.crypto.truststore import TrustStore
    from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions

    store = TrustStore([Path(folder)], [])
    await store.load()
    options = CertificateValidatorOptions.TRUSTED_VALIDATION | CertificateValidatorOptions.PEER_CLIENT
    return CertificateValidator(options, store)


class PasswordUsers:
    """asyncua user manager: a known user with the right password, nobody else (no anonymous)."""

    def __init__(self, users: dict[str, str]):
        self.users = users

    def get_user(
        self, iserver: Any, username: str | None = None, password: str | None = None, certificate: Any = None
    ) -> User | None:
        stored = self.users.get(username or "")
        if stored is None or password is None:
            return None
        _, salt, _ = stored.split(":")
        if hmac.compare_digest(hash_password(password, bytes.fromhex(salt)), stored):
            return User(role=UserRole.User, name=username)
        return None
