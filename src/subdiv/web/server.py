"""HTTP plumbing of the playground: static files and the JSON API on the standard library.

``http.server.ThreadingHTTPServer`` is enough for a local, single-user tool
and adds no dependency; see ``docs/web.md`` for why no framework.  Each
request is handled in its own thread, so a slow exact analysis does not
block redraws.

Security posture for a tool bound to loopback: only three static files are
served (no path ever touches the file system by name), request bodies are
capped, ``POST`` must be ``application/json`` (a cross-site page cannot send
that without a CORS preflight, which this server never grants), and while
bound to a loopback address the ``Host`` header must be a loopback name,
which defeats DNS rebinding.  Errors are one JSON line ``{"error": ...}``;
tracebacks go to the server's log only.
"""

from __future__ import annotations

import json
import socket
import sys
import threading
import traceback
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources

from ..errors import ResourceLimitError, SubdivError
from . import api

__all__ = ["make_server", "serve", "MAX_BODY_BYTES", "DEFAULT_HOST", "DEFAULT_PORT"]

MAX_BODY_BYTES = 1024 * 1024
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765

_STATIC = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/index.html": ("index.html", "text/html; charset=utf-8"),
    "/app.js": ("app.js", "text/javascript; charset=utf-8"),
    "/style.css": ("style.css", "text/css; charset=utf-8"),
}
_POST = {"/api/refine": api.refine, "/api/revolve": api.revolve, "/api/analyze": api.analyze}
_GET_API = {"/api/schemes": api.schemes}
_LOOPBACK_NAMES = {"127.0.0.1", "localhost", "::1", "[::1]"}


class HTTPError(Exception):
    def __init__(self, status: HTTPStatus, message: str, headers=()):
        super().__init__(message)
        self.status = status
        self.headers = tuple(headers)


def _static(name: str) -> bytes:
    return resources.files(__package__).joinpath("static", name).read_bytes()


def _is_loopback(host: str) -> bool:
    return host in _LOOPBACK_NAMES or host.startswith("127.")


def _status_of(exc: SubdivError) -> HTTPStatus:
    if isinstance(exc, ResourceLimitError):
        return HTTPStatus.REQUEST_ENTITY_TOO_LARGE
    return HTTPStatus.BAD_REQUEST


class Handler(BaseHTTPRequestHandler):
    """Routes ``GET`` (static files, ``/api/schemes``) and ``POST`` (``/api/refine``, ``/api/revolve``,
    ``/api/analyze``)."""

    server_version = "subdiv-playground"
    protocol_version = "HTTP/1.1"
    timeout = 30  # seconds of socket silence before a stalled client's thread is released

    # -- responses -------------------------------------------------------------
    def _send(self, status: HTTPStatus, body: bytes, ctype: str, headers=()) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        for k, v in headers:
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: HTTPStatus, obj, headers=()) -> None:
        body = json.dumps(obj, allow_nan=False, separators=(",", ":")).encode()
        self._send(status, body, "application/json", headers)

    def _error(self, status: HTTPStatus, message: str, headers=()) -> None:
        self._json(status, {"error": message, "status": int(status)}, headers)

    def log_message(self, fmt, *args):  # quiet unless asked; errors still go to stderr
        if getattr(self.server, "verbose", False):
            super().log_message(fmt, *args)

    # -- checks ----------------------------------------------------------------
    def _check_host(self) -> None:
        if not _is_loopback(self.server.server_address[0]):
            return
        host = (self.headers.get("Host") or "").strip()
        name = host.rsplit(":", 1)[0] if not host.endswith("]") else host
        if name.lower() not in _LOOPBACK_NAMES and not name.startswith("127."):
            raise HTTPError(HTTPStatus.FORBIDDEN, f"Host {host!r} not allowed; open the playground at "
                                                  f"http://127.0.0.1:{self.server.server_address[1]}/")

    def _body(self) -> bytes:
        if self.headers.get("Transfer-Encoding", "").lower() == "chunked":
            raise HTTPError(HTTPStatus.LENGTH_REQUIRED, "chunked bodies are not accepted; send Content-Length")
        length = self.headers.get("Content-Length")
        if length is None:
            raise HTTPError(HTTPStatus.LENGTH_REQUIRED, "Content-Length header required")
        try:
            n = int(length)
            if n < 0:
                raise ValueError
        except ValueError:
            raise HTTPError(HTTPStatus.BAD_REQUEST, f"bad Content-Length {length!r}") from None
        if n > MAX_BODY_BYTES:
            self._discard(n)
            raise HTTPError(HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                            f"request body of {n} bytes is over the limit of {MAX_BODY_BYTES} bytes")
        ctype = self.headers.get("Content-Type", "").split(";")[0].strip().lower()
        try:
            body = self.rfile.read(n)
        except TimeoutError:
            self.close_connection = True
            raise HTTPError(HTTPStatus.REQUEST_TIMEOUT, f"request body not received within {self.timeout} s") from None
        if len(body) < n:
            self.close_connection = True
            raise HTTPError(HTTPStatus.BAD_REQUEST, f"request body ended after {len(body)} of {n} bytes")
        if ctype != "application/json":
            raise HTTPError(HTTPStatus.UNSUPPORTED_MEDIA_TYPE,
                            f"Content-Type must be application/json, got {ctype or 'none'!r}")
        return body

    def _discard(self, n: int) -> None:
        # Reading a moderately oversized body lets the client see the 413 instead of a reset
        # connection; anything larger is cut off and the connection closed.
        self.close_connection = True
        if n <= 8 * MAX_BODY_BYTES:
            while n > 0:
                chunk = self.rfile.read(min(n, 65536))
                if not chunk:
                    break
                n -= len(chunk)

    # -- dispatch --------------------------------------------------------------
    def _handle(self, fn) -> None:
        try:
            self._check_host()
            fn()
        except HTTPError as exc:
            self._error(exc.status, str(exc), exc.headers)
        except SubdivError as exc:
            self._error(_status_of(exc), str(exc))
        except (BrokenPipeError, ConnectionResetError):
            self.close_connection = True
        except Exception:  # the client gets one line; the log gets the traceback
            traceback.print_exc(file=sys.stderr)
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, "internal error in the playground server (see its log)")

    def _path(self) -> str:
        return self.path.split("?", 1)[0].split("#", 1)[0]

    def _get(self) -> None:
        path = self._path()
        if path in _STATIC:
            name, ctype = _STATIC[path]
            self._send(HTTPStatus.OK, _static(name), ctype,
                       [("Content-Security-Policy", "default-src 'self'; img-src 'self' data: blob:")])
        elif path in _GET_API:
            self._json(HTTPStatus.OK, _GET_API[path]())
        elif path in _POST:
            raise HTTPError(HTTPStatus.METHOD_NOT_ALLOWED, f"{path} takes POST", [("Allow", "POST")])
        else:
            raise HTTPError(HTTPStatus.NOT_FOUND, f"no such page or API endpoint: {path}")

    def _post(self) -> None:
        path = self._path()
        if path not in _POST:
            if path in _STATIC or path in _GET_API:
                raise HTTPError(HTTPStatus.METHOD_NOT_ALLOWED, f"{path} takes GET", [("Allow", "GET, HEAD")])
            raise HTTPError(HTTPStatus.NOT_FOUND, f"no such API endpoint: {path}")
        req = api.parse_json(self._body())
        self._json(HTTPStatus.OK, _POST[path](req))

    def do_GET(self):  # noqa: N802 - http.server naming
        self._handle(self._get)

    def do_HEAD(self):  # noqa: N802
        self._handle(self._get)

    def do_POST(self):  # noqa: N802
        self._handle(self._post)

    def _not_allowed(self):
        def refuse():
            path = self._path()
            allow = "POST" if path in _POST else "GET, HEAD"
            raise HTTPError(HTTPStatus.METHOD_NOT_ALLOWED, f"method {self.command} not allowed on {path}",
                            [("Allow", allow)])

        self._handle(refuse)

    do_PUT = do_DELETE = do_PATCH = do_OPTIONS = _not_allowed  # noqa: N815


class _Server(ThreadingHTTPServer):
    # The stdlib's listen backlog of 5 resets connections under a burst of a few
    # dozen concurrent requests (measured in benchmarks/load_server.py).
    request_queue_size = 64


class _Server6(_Server):
    address_family = socket.AF_INET6


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, verbose: bool = False) -> ThreadingHTTPServer:
    """Create (bind) the playground server without starting it.

    Parameters
    ----------
    host : str
        Address to bind; the default ``127.0.0.1`` keeps the playground private.
    port : int
        TCP port; 0 picks a free one (read it back from ``server.server_address``).
    verbose : bool
        Log every request to stderr.

    Returns
    -------
    http.server.ThreadingHTTPServer
        Call ``serve_forever()`` to run it and ``shutdown()`` to stop it.

    Raises
    ------
    SubdivError
        If the address cannot be bound (port in use, bad host).

    Examples
    --------
    >>> srv = make_server(port=0)
    >>> srv.server_address[0]
    '127.0.0.1'
    >>> srv.server_close()
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise SubdivError(f"port must be an integer from 0 to 65535, got {port!r}")
    try:
        srv = (_Server6 if ":" in host else _Server)((host, port), Handler)
    except OSError as exc:
        raise SubdivError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    srv.daemon_threads = True
    srv.verbose = verbose
    return srv


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, verbose: bool = False, ready=None) -> None:
    """Run the playground until interrupted (``subdiv serve``).

    ``ready``, if given, is called with the URL once the socket is bound.

    Examples
    --------
    Blocking, so not run here; ``start_in_thread()`` is the non-blocking
    form for tests and notebooks.

    >>> serve(port=8765, ready=print)  # doctest: +SKIP
    http://127.0.0.1:8765/
    """
    srv = make_server(host, port, verbose)
    url = f"http://{_url_host(srv.server_address[0])}:{srv.server_address[1]}/"
    if ready is not None:
        ready(url)
    try:
        srv.serve_forever()
    finally:
        srv.server_close()


def _url_host(host: str) -> str:
    return f"[{host}]" if ":" in host else host


def start_in_thread(host: str = DEFAULT_HOST, port: int = 0):
    """Start a server in a daemon thread; returns ``(server, url)``.  For tests and notebooks.

    Examples
    --------
    >>> srv, url = start_in_thread()
    >>> url.startswith("http://127.0.0.1:")
    True
    >>> srv.shutdown(); srv.server_close()
    """
    srv = make_server(host, port)
    threading.Thread(target=srv.serve_forever, name="subdiv-playground", daemon=True).start()
    return srv, f"http://{_url_host(srv.server_address[0])}:{srv.server_address[1]}/"
