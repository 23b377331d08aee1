"""A frame's inputs served to Chromium over the loopback interface, and its pixels taken back.

Through a Playwright route every byte of a response crosses Playwright's pipe from Python as
base64 (``route.fulfill`` encodes a ``path=`` file just as it encodes ``body=`` bytes), and a page's
answer comes back as JSON: a course frame is 34 MB of mesh arrays and decoded images in and
4 MB of pixels out, about 3 s of CPU a frame. Here Chromium fetches them from an HTTP server on
127.0.0.1 in this process and posts the pixels back to it as one binary body. Each frame's files
lie under a path of its own, a random token, for as long as it is drawn: a late request of an
earlier page, or another local process, finds nothing there.
"""

from __future__ import annotations

import secrets
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

PAGE = b"<!doctype html><body></body>"
TIMEOUT_S = 60.0  # a connection idle this long is dropped (a page sends its frame's requests at once)


class Loopback:
    """One HTTP server on 127.0.0.1 for a renderer's frames (:meth:`frame`), on its own thread."""

    def __init__(self) -> None:
        self._frames: dict[str, tuple[dict[str, bytes], int]] = {}  # token -> files, the pixels' length
        self._posted: dict[str, bytes] = {}
        self._lock = threading.Lock()
        self._server = ThreadingHTTPServer(("127.0.0.1", 0), _handler(self))
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, name="vc10 loopback", daemon=True)
        self._thread.start()

    @property
    def origin(self) -> str:
        return f"http://127.0.0.1:{self._server.server_address[1]}"

    def frame(self, files: dict[str, bytes], pixels: int) -> str:
        """Serve ``files`` (name -> bytes) under a new token; returns the frame's page URL, whose
        ``data/NAME`` are the files and ``pixels`` takes one POST of exactly ``pixels`` bytes
        (:meth:`take`)."""
        token = secrets.token_urlsafe(16)
        with self._lock:
            self._frames[token] = files, pixels
        return f"{self.origin}/{token}/index.html"

    def take(self, url: str) -> bytes | None:
        """What the frame at ``url`` posted (None: nothing), its files no longer served."""
        token = url.split("/")[3]
        with self._lock:
            self._frames.pop(token, None)
            return self._posted.pop(token, None)

    def close(self) -> None:
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=5)

    def _get(self, token: str, name: str) -> bytes | None:
        with self._lock:
            frame = self._frames.get(token)
        if frame is None:
            return None
        files = frame[0]
        if name == "index.html":
            return PAGE
        return files.get(name[len("data/") :]) if name.startswith("data/") else None

    def _expected(self, token: str, name: str) -> int | None:
        """The length a POST to ``token``/``name`` must have, or None: nothing is taken there."""
        with self._lock:
            frame = self._frames.get(token)
            return frame[1] if frame is not None and name == "pixels" and token not in self._posted else None

    def _post(self, token: str, body: bytes) -> bool:
        with self._lock:
            if token not in self._frames or token in self._posted:
                return False
            self._posted[token] = body
            return True


def _handler(owner: Loopback) -> Any:
    class Handler(BaseHTTPRequestHandler):
        timeout = TIMEOUT_S

        def _parts(self) -> tuple[str, str]:
            token, _, name = self.path.lstrip("/").partition("/")
            return token, name

        def _reply(self, status: int, body: bytes = b"", kind: str = "application/octet-stream") -> None:
            self.send_response(status)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def do_GET(self) -> None:  # noqa: N802 (http.server's name)
            token, name = self._parts()
            body = owner._get(token, name)
            if body is None:
                self._reply(404)
            else:
                self._reply(200, body, "text/html" if name == "index.html" else "application/octet-stream")

        def do_POST(self) -> None:  # noqa: N802
            token, name = self._parts()
            expect = owner._expected(token, name)  # before a byte of the body is read
            if expect is None:
                self._reply(404)
                return
            try:
                length = int(self.headers.get("Content-Length") or "")
            except ValueError:
                self._reply(400)
                return
            if length != expect:
                self._reply(413)
                return
            body = self.rfile.read(length)
            self._reply(204 if len(body) == length and owner._post(token, body) else 400)

        def log_message(self, *args: object) -> None:  # nothing printed for a frame's requests
            pass

    return Handler
