"""Security of ``actgen serve opcua``: anonymous only on loopback; certificates and users otherwise."""

from __future__ import annotations

import stat
from pathlib import Path

import pytest
from asyncua import Client, ua
from asyncua.crypto.cert_gen import setup_self_signed_certificate
from cryptography.x509.oid import ExtendedKeyUsageOID
from opcua_helpers import MODELS, ServerProcess, actgen, pose, program, run, state, wait_state

pytestmark = pytest.mark.opcua
PASSWORD = "cell-operator-7"


@pytest.mark.parametrize("address", ["0.0.0.0", "192.0.2.10", "[::]", "cell-pc.example"])
def test_anonymous_serving_off_loopback_is_refused_before_anything_opens(address):
    done = actgen("serve", "opcua", "--library", str(MODELS), "--endpoint", f"opc.tcp://{address}:4840")
    assert done.returncode == 2 and done.stdout == ""
    assert "not a loopback address" in done.stderr and "--cert" in done.stderr and "Traceback" not in done.stderr


def test_a_malformed_endpoint_is_an_input_error():
    done = actgen("serve", "opcua", "--endpoint", "http://127.0.0.1:4840")
    assert done.returncode == 2 and "expected opc.tcp://HOST:PORT" in done.stderr


def test_make_cert_writes_a_private_key_only_its_owner_reads(tmp_path):
    done = actgen("serve", "opcua", "--make-cert", str(tmp_path / "pki"))
    assert done.returncode == 0, done.stderr
    key, cert = tmp_path / "pki" / "server-key.pem", tmp_path / "pki" / "server-cert.der"
    assert stat.S_IMODE(key.stat().st_mode) == 0o600 and b"PRIVATE KEY" in key.read_bytes()
    assert cert.read_bytes()[:1] == b"\x30"  # DER: an ASN.1 SEQUENCE
    again = actgen("serve", "opcua", "--make-cert", str(tmp_path / "pki"))
    assert again.returncode == 2 and "exists" in again.stderr and key.read_bytes() == key.read_bytes()


def test_add_user_stores_a_salted_hash_not_the_password(tmp_path):
    users = tmp_path / "users"
    assert actgen("serve", "opcua", "--add-user", str(users), "operator", stdin=PASSWORD + "\n").returncode == 0
    text = users.read_text()
    assert text.startswith("operator:pbkdf2-sha256:") and PASSWORD not in text
    assert stat.S_IMODE(users.stat().st_mode) == 0o600
    short = actgen("serve", "opcua", "--add-user", str(users), "guest", stdin="short\n")
    assert short.returncode == 2 and "at least 8" in short.stderr and "guest" not in users.read_text()


@pytest.fixture(scope="module")
def secure_server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("secure")
    assert actgen("serve", "opcua", "--make-cert", str(folder / "pki")).returncode == 0
    assert (
        actgen("serve", "opcua", "--add-user", str(folder / "users"), "operator", stdin=PASSWORD + "\n").returncode == 0
    )
    server = ServerProcess("--cell", "dry", "--cert", str(folder / "pki"), "--users", str(folder / "users"))
    yield server, folder
    assert server.stop() == 0


async def _client_certificate(folder: Path) -> str:
    key, cert = folder / "client-key.pem", folder / "client-cert.der"
    await setup_self_signed_certificate(
        key, cert, "urn:actgen:test-client", "localhost", [ExtendedKeyUsageOID.CLIENT_AUTH], {}
    )
    return f"Basic256Sha256,SignAndEncrypt,{cert},{key}"


def test_the_secure_server_takes_only_encrypted_user_logins(secure_server):
    server, folder = secure_server

    async def attempt(security: str | None, user: str | None, password: str | None) -> str:
        client = Client(server.url)
        client.application_uri = "urn:actgen:test-client"
        if security:
            await client.set_security_string(security)
        if user:
            client.set_user(user)
            client.set_password(password)
        try:
            async with client:
                pick = await program(client, "Skills", "pick")
                await pick.call_method(
                    "0:Start", pose(0.4, -0.25, 0.15), pose(0.4, -0.25, 0.031), pose(0.4, -0.25, 0.2)
                )
                return await wait_state(pick, "Ready", 10)
        except (ua.UaError, OSError, TimeoutError) as exc:
            return f"refused: {type(exc).__name__}"

    async def scenario():
        security = await _client_certificate(folder)
        return (
            await attempt(None, None, None),
            await attempt(security, None, None),
            await attempt(security, "operator", "wrong-password"),
            await attempt(security, "operator", PASSWORD),
        )

    anonymous_plain, anonymous_encrypted, wrong_password, operator = run(scenario())
    assert anonymous_plain.startswith("refused") and anonymous_encrypted.startswith("refused")
    assert wrong_password.startswith("refused")
    assert operator == "Ready"
    assert "Basic256Sha256 SignAndEncrypt" in "".join(server.lines)


def test_a_trust_folder_admits_only_its_client_certificates(tmp_path):
    async def certificates():
        trusted = await _client_certificate(tmp_path / "trusted")
        stranger = await _client_certificate(tmp_path / "stranger")
        return trusted, stranger

    (tmp_path / "trusted").mkdir()
    (tmp_path / "stranger").mkdir()
    trusted, stranger = run(certificates())
    (tmp_path / "trust").mkdir()
    (tmp_path / "trust" / "client.der").write_bytes((tmp_path / "trusted" / "client-cert.der").read_bytes())
    assert actgen("serve", "opcua", "--make-cert", str(tmp_path / "pki")).returncode == 0
    assert (
        actgen("serve", "opcua", "--add-user", str(tmp_path / "users"), "operator", stdin=PASSWORD + "\n").returncode
        == 0
    )
    server = ServerProcess(
        "--cell",
        "dry",
        "--cert",
        str(tmp_path / "pki"),
        "--users",
        str(tmp_path / "users"),
        "--trust",
        str(tmp_path / "trust"),
        fresh=True,  # the serve command's one start as a user's shell starts it (python -m actgen)
    )

    async def browse(security: str) -> str:
        client = Client(server.url)
        client.application_uri = "urn:actgen:test-client"
        await client.set_security_string(security)
        client.set_user("operator")
        client.set_password(PASSWORD)
        try:
            async with client:
                return await state(await program(client, "Skills", "pick"))
        except (ua.UaError, OSError, TimeoutError) as exc:
            return f"refused: {type(exc).__name__}"

    try:
        admitted, refused = run(browse(trusted)), run(browse(stranger))
    finally:
        assert server.stop() == 0
    assert admitted == "Ready" and refused.startswith("refused")
