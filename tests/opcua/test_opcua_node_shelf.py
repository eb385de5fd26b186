"""The standard address space from the shelf in the user cache: read back whole, a damaged shelf
rebuilt, two starts racing to store it, the cache switched off (serve/opcua/nodeshelf.py)."""

from __future__ import annotations

import asyncio
import json
import shutil

import pytest
from asyncua import Server, ua

from actgen.serve.opcua import nodeshelf

pytestmark = pytest.mark.opcua


async def _standard_facts(server: Server) -> tuple[list[str], str, list[str]]:
    """What a client would see of the standard nodes: namespaces, the Server object, Objects' children."""
    namespaces = await server.get_node(ua.NodeId(ua.ObjectIds.Server_NamespaceArray)).read_value()
    name = (await server.get_node(ua.NodeId(ua.ObjectIds.Server)).read_browse_name()).Name
    children = [(await node.read_browse_name()).Name for node in await server.nodes.objects.get_children()]
    return namespaces, name, children


def _start() -> tuple[Server, tuple]:
    async def start():
        server = await nodeshelf.initialised(Server)
        return server, await _standard_facts(server)

    return asyncio.run(start())


@pytest.fixture(scope="module")
def sound_shelf():
    """The session's shelf (the one the test servers use), built here if no server made it yet."""
    folder = nodeshelf.shelf_folder()
    assert folder is not None
    if not folder.is_dir():
        _start()
    assert (folder / nodeshelf.DIGEST).is_file()
    return folder


def test_a_start_with_a_shelf_reads_the_same_standard_nodes(sound_shelf):
    nodeshelf.STATS.clear()
    _, facts = _start()
    assert nodeshelf.STATS == {"hit": 1}
    namespaces, name, children = facts
    assert namespaces[0] == "http://opcfoundation.org/UA/"
    assert name == "Server" and "Server" in children and "Aliases" in children


def test_a_damaged_shelf_falls_back_to_the_normal_init_and_is_rebuilt(sound_shelf, tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    folder = nodeshelf.shelf_folder()
    shutil.copytree(sound_shelf, folder)
    folder.parent.chmod(0o700)  # private whatever the umask (copytree made it)
    data = folder / f"{nodeshelf.NAME}.dat"
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])  # a start killed while copying, a full disk
    nodeshelf.STATS.clear()
    _, facts = _start()
    assert nodeshelf.STATS == {"damaged": 1, "miss": 1, "stored": 1}
    assert facts[1] == "Server" and "Server" in facts[2]
    assert nodeshelf._sound(folder)  # the new shelf, and the next start reads it
    nodeshelf.STATS.clear()
    _, again = _start()
    assert nodeshelf.STATS == {"hit": 1} and again == facts


def test_a_shelf_with_a_file_missing_or_no_digest_is_damaged(sound_shelf, tmp_path):
    for broken in ("nodes.dir", nodeshelf.DIGEST):
        copy = tmp_path / broken
        shutil.copytree(sound_shelf, copy)
        (copy / broken).unlink()
        assert not nodeshelf._sound(copy)
    garbled = tmp_path / "garbled"
    shutil.copytree(sound_shelf, garbled)
    assert nodeshelf._sound(garbled)
    data = bytearray((garbled / "nodes.dat").read_bytes())
    data[len(data) // 2] ^= 0xFF  # one flipped bit pattern: same size, other bytes
    (garbled / "nodes.dat").write_bytes(bytes(data))
    assert not nodeshelf._sound(garbled)
    assert json.loads((garbled / nodeshelf.DIGEST).read_text())["files"]["nodes.dat"]


def test_two_starts_storing_at_once_keep_one_whole_shelf(sound_shelf, tmp_path):
    target = tmp_path / "shelf"
    first, second = tmp_path / ".staging-1", tmp_path / ".staging-2"
    for staging in (first, second):
        shutil.copytree(sound_shelf, staging)
        (staging / nodeshelf.DIGEST).unlink()  # as asyncua left it: the shelf, not yet sealed
    nodeshelf.STATS.clear()
    nodeshelf._publish(first, target)
    nodeshelf._publish(second, target)  # the folder is there now: this copy is dropped
    assert nodeshelf.STATS == {"stored": 1, "unstorable": 1}
    assert not first.exists() and not second.exists()
    assert nodeshelf._sound(target)


def test_the_cache_switched_off_builds_the_nodes_and_keeps_no_shelf(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    assert nodeshelf.shelf_folder() is None
    nodeshelf.STATS.clear()
    _, facts = _start()
    assert nodeshelf.STATS == {"miss": 1} and facts[1] == "Server"
    assert list(tmp_path.iterdir()) == []


def test_a_shelf_without_its_marker_is_damaged(sound_shelf, tmp_path):
    copy = tmp_path / "marker"
    shutil.copytree(sound_shelf, copy)
    assert nodeshelf._sound(copy)
    (copy / nodeshelf.NAME).unlink()  # a cleaner removing empty files: asyncua would rewrite the shelf in place
    assert not nodeshelf._sound(copy)


def test_a_shelf_others_can_write_is_never_opened_nor_replaced(sound_shelf, tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    folder = nodeshelf.shelf_folder()
    shutil.copytree(sound_shelf, folder)
    folder.parent.chmod(0o700)  # private whatever the umask (copytree made it)
    folder.chmod(0o777)  # anyone could have planted its pickle
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    nodeshelf.STATS.clear()
    _, facts = _start()
    assert nodeshelf.STATS == {"unusable": 1} and facts[1] == "Server"
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_a_shelf_that_cannot_be_written_leaves_a_server_that_starts(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    normal_init = Server.init

    async def init(self, shelf_file=None):
        if shelf_file is not None:
            raise OSError(28, "No space left on device")  # the first start's shelf on a full disk
        await normal_init(self)

    monkeypatch.setattr(Server, "init", init)
    nodeshelf.STATS.clear()
    _, facts = _start()
    assert nodeshelf.STATS == {"miss": 1, "unstorable": 1} and facts[1] == "Server"
    assert not list(nodeshelf.shelf_folder().parent.iterdir())  # no staging folder left behind
