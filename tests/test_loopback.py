"""The chromium backend's loopback server (vc10.browser.loopback): a frame's files under its own
token while it is drawn, its pixels taken once, nothing for anyone else."""

from __future__ import annotations

import urllib.error
import urllib.request

import pytest

from vc10.browser.loopback import Loopback


@pytest.fixture
def loop():
    server = Loopback()
    yield server
    server.close()


_OPEN = urllib.request.build_opener(urllib.request.ProxyHandler({})).open  # 127.0.0.1 itself, whatever http_proxy says


def _get(url: str) -> tuple[int, bytes]:
    try:
        with _OPEN(url, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, b""


def _post(url: str, body: bytes) -> int:
    try:
        with _OPEN(urllib.request.Request(url, data=body, method="POST"), timeout=10) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_a_frame_serves_its_files_and_takes_its_pixels_once(loop):
    data = bytes(range(256)) * 4096  # 1 MB, every byte value
    url = loop.frame({"positions.bin": data}, 4)
    base = url.rsplit("/", 1)[0]
    assert url.startswith("http://127.0.0.1:") and url.endswith("/index.html")
    assert _get(url)[0] == 200
    assert _get(base + "/data/positions.bin") == (200, data)
    assert _get(base + "/data/normals.bin")[0] == 404
    assert _get(base + "/positions.bin")[0] == 404  # files only under data/
    assert _post(base + "/pixels", b"\x01\x02\x03\x04") == 204
    assert _post(base + "/pixels", b"\x05") == 404  # one answer a frame
    assert loop.take(url) == b"\x01\x02\x03\x04"
    assert _get(base + "/data/positions.bin")[0] == 404  # taken: served no more
    assert _post(base + "/pixels", b"\x05") == 404
    assert loop.take(url) is None


def test_frames_are_apart_and_a_token_is_not_guessed(loop):
    a, b = loop.frame({"x.bin": b"a"}, 4), loop.frame({"x.bin": b"b"}, 4)
    assert a.split("/")[3] != b.split("/")[3] and len(a.split("/")[3]) >= 16
    assert _get(a.rsplit("/", 1)[0] + "/data/x.bin") == (200, b"a")
    assert _get(b.rsplit("/", 1)[0] + "/data/x.bin") == (200, b"b")
    assert _get(loop.origin + "/notatoken/data/x.bin")[0] == 404
    assert _post(loop.origin + "/notatoken/pixels", b"1") == 404
    assert _post(a.rsplit("/", 1)[0] + "/pixels", b"") == 413  # only the frame's own length
    assert _post(a.rsplit("/", 1)[0] + "/pixels", b"12345") == 413
    assert loop.take(a) is None and loop.take(b) is None


def test_a_post_not_asked_for_is_answered_before_its_body_is_read(loop):
    """A local process that claims a huge body gets its answer at once: nothing is read or kept."""
    import socket

    url = loop.frame({}, 4)
    port, token = int(loop.origin.rsplit(":", 1)[1]), url.split("/")[3]
    for path, length, answer in (
        (f"/{token}/pixels", 100_000_000, b"413"),
        ("/notatoken/pixels", 100_000_000, b"404"),
        (f"/{token}/pixels", "abc", b"400"),
    ):
        with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
            s.sendall(f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Length: {length}\r\n\r\n".encode())
            status = s.recv(200).split(b" ")[1]
        assert status == answer, (path, length, status)
    assert _post(url.rsplit("/", 1)[0] + "/pixels", b"abcd") == 204 and loop.take(url) == b"abcd"
