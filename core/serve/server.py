"""`ShowFaceServer`: the page, its JavaScript and a WebSocket per page, on one port.

    server = ShowFaceServer(load_character("demo"), port=0).start()   # 127.0.0.1, a free port
    print(server.url)                                                 # http://127.0.0.1:PORT/
    ...; server.stop()                                                # ends every thread

The event loop runs on one thread of its own; each page gets a Session (a core Player) whose
frames come back through `loop.call_soon_threadsafe`. Safety: loopback by default; only the
files of core/serve/static are served (no path from a request is ever opened); the Host
header must name this server when it is on loopback (DNS rebinding) and a WebSocket's Origin
must be this server (another site's page cannot drive it); stories are size- and rate-limited.
"""
from __future__ import annotations

import asyncio
import http
import ipaddress
import json
import logging
import threading
from importlib import resources
from urllib.parse import urlsplit

from websockets.asyncio.server import ServerConnection, serve
from websockets.datastructures import Headers
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Response

from core.errors import ShowFaceError
from core.render.generators import generator_class
from core.serve.protocol import Limits, RateLimit, notice, parse_request, reply
from core.serve.session import Session

STATIC = {"/": ("player.html", "text/html; charset=utf-8"),
          "/player.html": ("player.html", "text/html; charset=utf-8"),
          "/showface.js": ("showface.js", "text/javascript; charset=utf-8"),
          "/page.js": ("page.js", "text/javascript; charset=utf-8"),
          "/player.css": ("player.css", "text/css; charset=utf-8"),
          "/favicon.svg": ("favicon.svg", "image/svg+xml"),
          "/favicon.ico": ("favicon.svg", "image/svg+xml")}
WS_PATH = "/ws"
log = logging.getLogger("showface.serve")


def _static(name: str) -> bytes:
    return resources.files("core.serve").joinpath("static", name).read_bytes()


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _origin(text: str) -> str:
    """An origin as browsers send it ("https://example.org:8443"), or ShowFaceError: anything
    else could never match, and the page the user meant to allow would be refused."""
    url = urlsplit(text.strip())
    if url.scheme not in ("http", "https") or not url.hostname or url.path not in ("", "/") \
            or url.query or url.fragment or "*" in text:
        raise ShowFaceError(f"--allow-origin {text!r} is not an origin",
                            hint="give the other site as scheme://host[:port], e.g. "
                                 "https://example.org (no path, no wildcard)")
    return f"{url.scheme}://{url.netloc.lower()}"


class ShowFaceServer:
    def __init__(self, character, *, host: str = "127.0.0.1", port: int = 0, size: int = 256,
                 generator: str = "fix", limits: Limits | None = None,
                 allow_origins: tuple[str, ...] = ()):
        """allow_origins: other sites' pages (e.g. "https://example.org") that may use the
        player besides this server's own page."""
        self.character, self.host, self.port = character, host, int(port)
        self.allow_origins = {_origin(o) for o in allow_origins}
        generator_class(generator)   # an unknown kernel is refused now, not at every page's connect
        self.size, self.generator = int(size), generator
        self.limits = limits or Limits()
        self.sessions: set[Session] = set()
        self.bytes_sent = 0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._start_error: BaseException | None = None
        self._files = {path: (_static(name), ctype) for path, (name, ctype) in STATIC.items()}

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    # ---- life ------------------------------------------------------------------------------
    def start(self) -> "ShowFaceServer":
        self._thread = threading.Thread(target=self._run, name="showface-serve", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._start_error is not None:
            self._thread.join()
            err = self._start_error
            raise ShowFaceError(f"cannot listen on {self.host}:{self.port}: {err}",
                                hint="choose another --port or --host") from None
        return self

    def stop(self) -> None:
        if self._loop is None or self._thread is None:
            return
        fut = asyncio.run_coroutine_threadsafe(self._shutdown(), self._loop)
        fut.result(timeout=30)
        self._thread.join(timeout=30)
        self._thread = None

    def __enter__(self) -> "ShowFaceServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _run(self) -> None:
        asyncio.run(self._main())

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stopping = asyncio.Event()
        try:
            self._server = await serve(self._connection, self.host, self.port,
                                       process_request=self._http,
                                       max_size=self.limits.max_message_bytes,
                                       compression=None, logger=log)
        except OSError as exc:
            self._start_error = exc
            self._ready.set()
            return
        self.port = self._server.sockets[0].getsockname()[1]
        self._ready.set()
        await self._stopping.wait()
        self._server.close()
        await self._server.wait_closed()

    async def _shutdown(self) -> None:
        self._stopping.set()

    # ---- HTTP: the page, its scripts, and the checks before a WebSocket --------------------
    def _host_ok(self, request) -> bool:
        if not is_loopback(self.host):
            return True
        host = (request.headers.get("Host") or "").rsplit(":", 1)[0].strip("[]")
        return is_loopback(host)

    def _http(self, connection: ServerConnection, request) -> Response | None:
        if not self._host_ok(request):
            return connection.respond(http.HTTPStatus.MISDIRECTED_REQUEST,
                                      "this server answers only to the loopback address\n")
        path = request.path.split("?", 1)[0]
        if path == WS_PATH:
            origin = request.headers.get("Origin")
            own = "http://" + request.headers.get("Host", "")
            if origin is not None and origin.rstrip("/") not in {own, *self.allow_origins}:
                return connection.respond(http.HTTPStatus.FORBIDDEN,
                                          "WebSocket from another origin refused\n")
            return None  # go on with the handshake
        if path not in self._files:
            return connection.respond(http.HTTPStatus.NOT_FOUND, "not found\n")
        body, ctype = self._files[path]
        headers = Headers([
            ("Content-Type", ctype), ("Content-Length", str(len(body))),
            ("Cache-Control", "no-store"), ("X-Content-Type-Options", "nosniff"),
            ("Content-Security-Policy", "default-src 'self'; img-src 'self' blob: data:; "
                                        "connect-src 'self'; object-src 'none'"),
            ("Connection", "close")])
        return Response(200, "OK", headers, body)

    # ---- one page --------------------------------------------------------------------------
    async def _connection(self, ws: ServerConnection) -> None:
        if len(self.sessions) >= self.limits.max_sessions:
            await ws.send(notice("error", message=f"this server plays for at most "
                                 f"{self.limits.max_sessions} pages at once; try again later"))
            await ws.close(1013, "too many pages")
            return
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue = asyncio.Queue()
        max_queued = self.limits.max_queued

        def put(message) -> None:          # on the loop thread
            # a slow page: drop video frames, never sound or notices
            if queue.qsize() >= max_queued and isinstance(message, bytes) and message[0] == 1:
                return
            queue.put_nowait(message)

        def send(message) -> None:         # any thread
            loop.call_soon_threadsafe(put, message)

        session = await asyncio.to_thread(Session, self.character, send, size=self.size,
                                          generator=self.generator, limits=self.limits)
        self.sessions.add(session)
        sender = asyncio.create_task(self._sender(ws, queue))
        watcher = asyncio.create_task(self._watch(session))
        send(notice("hello", character=self.character.name, size=self.size,
                    limits={"max_fml_bytes": self.limits.max_fml_bytes,
                            "rate": self.limits.rate, "burst": self.limits.burst}))
        bucket = RateLimit(self.limits.rate, self.limits.burst)
        try:
            async for message in ws:
                await self._request(session, bucket, message, send)
        except ConnectionClosed:
            pass
        finally:
            watcher.cancel()
            sender.cancel()
            self.sessions.discard(session)
            await asyncio.to_thread(session.close)

    async def _request(self, session: Session, bucket: RateLimit, message, send) -> None:
        rid = None
        try:
            rid = _request_id(message)
            req = parse_request(message, self.limits)
            cost = self.limits.load_cost if req.type in ("load", "append", "edit") else 1.0
            if not bucket.allow(cost):
                raise ShowFaceError(f"too many requests: at most {self.limits.rate:g} a second",
                                    hint="slow down; this request was ignored")
            result = await asyncio.to_thread(session.handle, req)
            send(reply(rid, result))
        except ShowFaceError as exc:
            send(reply(rid, error=exc.format()))
        except Exception as exc:  # a bug: tell the page, keep serving
            log.exception("request failed")
            send(reply(rid, error=f"internal error: {type(exc).__name__}: {exc}"))

    async def _sender(self, ws: ServerConnection, queue: asyncio.Queue) -> None:
        try:
            while True:
                message = await queue.get()
                await ws.send(message)
                self.bytes_sent += len(message)
        except ConnectionClosed:
            pass

    async def _watch(self, session: Session) -> None:
        while True:
            await asyncio.sleep(0.25)
            session.check_player()


def _request_id(message) -> int | None:
    """The id of a request that may be bad otherwise, so the page can match the error."""
    if isinstance(message, str) and len(message) < 8 * 1024 * 1024:
        try:
            rid = json.loads(message).get("id")
            return rid if isinstance(rid, int) and not isinstance(rid, bool) else None
        except (ValueError, AttributeError):
            return None
    return None
