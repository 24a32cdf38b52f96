"""The HTTP API and the page: ``create_app(session, store)`` builds the FastAPI application.

Security model (issues 8 and 24; docs/security.md): every request that can move the drone or change state
(``POST``) needs ``Authorization: Bearer <token>`` (in the header only: a token in a URL lands in logs); read-only
views (``GET``, the event streams) are open to clients on the loopback address and need the token from anywhere
else. Every request's ``Host`` must be a loopback name, an IP address, the bound host or a configured name (DNS
rebinding), and a request that carries an ``Origin`` (every WebSocket handshake, every cross-site fetch) must come
from this server's own origin or a listed CORS origin (cross-site WebSocket hijacking). Wrong tokens put the client
on a back-off (429 with ``Retry-After``). CORS is closed unless origins are listed. Bodies are limited to
``max_body_bytes`` (declared or streamed: 413) and validated, query integers are bounded, every error answers
``{"error": code, "detail": message}`` and every response carries the security headers (errors and 500s too).

Missions run in a worker thread (:class:`~flexifly.web.runner.MissionRunner`, one at a time; a second submission
answers 409). Streams tail the store by event ``seq``, so a client that reconnects, or a server that restarted,
loses nothing.
"""

from __future__ import annotations

import asyncio
import ipaddress
import json
import logging
import re
import struct
import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fastapi import Depends, FastAPI, Query, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.middleware.cors import CORSMiddleware
from starlette.types import ASGIApp, Message, Receive, Scope, Send

import flexifly
from flexifly.assistant.answer_check import answer_problem
from flexifly.assistant.tasks.words import item_name
from flexifly.errors import FlexiFlyError
from flexifly.store.base import (
    FINAL,
    Event,
    EventKind,
    MissionRecord,
    MissionStatus,
    MissionTransitionError,
    Store,
)
from flexifly.store.check import StoreError
from flexifly.web.protocol import AssistantSession, Integration
from flexifly.web.runner import BusyError, MissionRunner, SubmitError
from flexifly.web.schemas import (
    Accepted,
    AnswerIn,
    CamerasOut,
    CancelOut,
    CommandIn,
    ErrorOut,
    EventOut,
    EventsOut,
    HealthOut,
    ImageRef,
    MapOut,
    MissionDetail,
    MissionsOut,
    MissionSummary,
    TrackPoint,
)
from flexifly.web.tokens import Backoff, TokenStore

STATIC = Path(__file__).parent / "static"
LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]", "localhost.localdomain")
MAX_QUERY_INT = 2**53
"""Largest integer a query parameter takes (``offset``, ``after``): beyond it SQLite's 64-bit integers overflow, and
2**53 is the largest integer a browser's JavaScript holds exactly."""
_SEQ_HEADER = re.compile(r"[0-9]{1,16}")
log = logging.getLogger("flexifly.web")
PLAN_MARGIN_PX = 40.0  # flexifly.world.render.render_plan's margin around the plan
_PNG = "image/png"
_ERRORS: dict[int | str, dict[str, Any]] = {
    c: {"model": ErrorOut} for c in (400, 401, 403, 404, 409, 413, 422, 429)
}


@dataclass(frozen=True)
class WebSettings:
    """Server limits and policies; defaults are the safe ones."""

    max_body_bytes: int = 16 * 1024
    """Largest request body: a command is at most 500 characters, so 16 KiB is generous."""
    open_loopback_reads: bool = True
    """Let loopback clients read (GET, streams) without a token. Behind a reverse proxy on the same host every client
    looks like loopback: turn this off there."""
    cors_origins: tuple[str, ...] = ()
    """Origins allowed to call the API from a browser; empty = CORS closed."""
    allowed_hosts: tuple[str, ...] = ()
    """Host names accepted in the ``Host`` header besides loopback names, IP addresses and ``bound_host`` (the
    DNS-rebinding guard: a page elsewhere reaches this server only through a name of its own, which is refused)."""
    bound_host: str | None = None
    """The address the server binds (``flexifly serve --host``); accepted as a ``Host``."""
    submit_wait_s: float = 15.0
    """How long a submission waits for the assistant to create the mission before answering."""
    stream_poll_s: float = 0.2
    """How often a stream looks for new events in the store, s."""
    heartbeat_s: float = 15.0
    """Comment line sent on an idle server-sent event stream, s (keeps proxies from closing it)."""
    shutdown_wait_s: float = 30.0
    """On shutdown, how long to wait for a cancelled mission's drone to return and land, s."""


class ApiError(Exception):
    """An error answer: HTTP status, short code, message (and extra response headers, e.g. ``Retry-After``)."""

    def __init__(
        self,
        status: int,
        code: str,
        detail: str,
        mission_id: str | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.status, self.code, self.detail, self.mission_id = status, code, detail, mission_id
        self.headers = headers


class BodyLimit:
    """ASGI middleware: answer 413 when a request body exceeds ``limit`` bytes, declared or streamed (chunked).

    A streamed body that grows past the limit is answered 413 at once; the application then sees the client gone
    and whatever it still tries to send is dropped."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = dict(scope.get("headers") or []).get(b"content-length")
        if declared is not None and (
            not declared.isdigit() or len(declared) > 12 or int(declared) > self.limit
        ):
            await _too_large(self.limit, scope, receive, send)
            return
        seen = 0
        answered = False

        async def counted() -> Message:
            nonlocal seen, answered
            if answered:
                return {"type": "http.disconnect"}
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    answered = True
                    await _too_large(self.limit, scope, receive, send)
                    return {"type": "http.disconnect"}
            return msg

        async def guarded(msg: Message) -> None:
            if not answered:
                await send(msg)

        try:
            await self.app(scope, counted, guarded)
        except Exception:
            if not answered:  # a real failure: the error middleware answers 500
                raise


async def _too_large(limit: int, scope: Scope, receive: Receive, send: Send) -> None:
    body = ErrorOut(error="too_large", detail=f"request body is larger than {limit} bytes")
    await JSONResponse(body.model_dump(exclude_none=True), status_code=413)(scope, receive, send)


class Guard:
    """ASGI middleware: the ``Host`` check (DNS rebinding) and the ``Origin`` check (cross-site requests,
    WebSocket hijacking), for HTTP and WebSocket alike.

    ``Host`` passes when it is a loopback name, an IP address (a rebinding attack needs a name of its own), the
    bound host or one of ``WebSettings.allowed_hosts``. ``Origin`` passes when absent (not a browser, or a
    same-origin GET), when it is this server's own origin (scheme-less compare with ``Host``) or a listed CORS
    origin; ``Origin: null`` (sandboxed frames, files) is refused. A refused HTTP request gets 403 (Host: 400); a
    refused WebSocket handshake is closed before it is accepted (the client sees 403)."""

    def __init__(self, app: ASGIApp, settings: WebSettings) -> None:
        self.app = app
        self.hosts = {h.lower() for h in (*LOOPBACK_HOSTS, *settings.allowed_hosts)}
        if settings.bound_host and settings.bound_host not in ("0.0.0.0", "::"):
            self.hosts.add(settings.bound_host.lower().strip("[]"))
        self.origins = {o.rstrip("/").lower() for o in settings.cors_origins}

    def host_ok(self, host: str) -> bool:
        name = host.strip().lower()
        if name.startswith("["):  # [v6]:port
            name = name[1:].partition("]")[0]
        elif name.count(":") == 1:
            name = name.partition(":")[0]
        if name in self.hosts:
            return True
        try:
            ipaddress.ip_address(name)
        except ValueError:
            return False
        return True

    def origin_ok(self, origin: str, host: str) -> bool:
        o = origin.strip().rstrip("/").lower()
        if o in self.origins:
            return True
        scheme, sep, netloc = o.partition("://")
        return bool(sep) and scheme in ("http", "https", "ws", "wss") and netloc == host.strip().lower()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope.get("headers") or []}
        host = headers.get("host", "")
        problem: tuple[int, str, str] | None = None
        if not self.host_ok(host):
            problem = (
                400,
                "bad_host",
                f"Host '{host[:64]}' is not a name of this server (DNS rebinding guard)",
            )
        elif "origin" in headers and not self.origin_ok(headers["origin"], host):
            origin = headers["origin"][:64]
            problem = (403, "forbidden_origin", f"requests from origin '{origin}' are not allowed")
        elif headers.get("sec-fetch-site") == "cross-site" and str(scope.get("path", "")).startswith("/api/"):
            problem = (403, "forbidden_origin", "cross-site requests to the API are not allowed")
        if problem is None:
            await self.app(scope, receive, send)
            return
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 4403, "reason": problem[2][:120]})
            return
        await _error(*problem)(scope, receive, send)


class SecurityHeaders:
    """ASGI middleware: a strict Content-Security-Policy (no external assets) and the usual hardening headers."""

    HEADERS = (
        (
            b"content-security-policy",
            b"default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; style-src 'self'; "
            b"script-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'",
        ),
        (b"x-content-type-options", b"nosniff"),
        (b"x-frame-options", b"DENY"),
        (b"referrer-policy", b"no-referrer"),
    )

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(msg: Message) -> None:
            if msg["type"] == "http.response.start":
                names = {k.lower() for k, _ in msg.get("headers", [])}
                msg["headers"] = [*msg.get("headers", []), *(h for h in self.HEADERS if h[0] not in names)]
            await send(msg)

        await self.app(scope, receive, send_with_headers)


class _FlexiFlyApp(FastAPI):
    """FastAPI with the security headers outside everything, the 500 answer of the error middleware included."""

    def build_middleware_stack(self) -> ASGIApp:
        return SecurityHeaders(super().build_middleware_stack())


def is_loopback(host: str | None) -> bool:
    """True for 127.0.0.0/8, ::1 and IPv4-mapped loopback addresses."""
    if not host:
        return False
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        return False
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback


def _bearer(header: str | None) -> str | None:
    if not header:
        return None
    scheme, _, value = header.partition(" ")
    return value.strip() if scheme.lower() == "bearer" and value.strip() else ""


def create_app(
    session: AssistantSession,
    store: Store,
    tokens: TokenStore | None = None,
    settings: WebSettings | None = None,
    recover: bool = True,
    backoff: Backoff | None = None,
    integrations: tuple[Integration, ...] = (),
) -> FastAPI:
    """The FlexiFly web application over ``session`` (the assistant) and ``store`` (what it writes).

    ``tokens`` defaults to the ``api_tokens`` table in the store's SQLite file. With ``recover`` (the default), the
    session marks missions left running by a previous process as interrupted and brings the drone to a safe state.
    ``backoff``: the wrong-token back-off (default :class:`~flexifly.web.tokens.Backoff`'s).
    ``integrations`` (the MQTT / webhook bridge) start and stop with the server; their state is on ``/api/state``.
    """
    settings = settings or WebSettings()
    if tokens is None:
        tokens = TokenStore(getattr(store, "path", ":memory:"))
    if recover:
        session.recover()
    runner = MissionRunner(session, store)
    api = _Api(session, store, tokens, runner, settings, backoff or Backoff())

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        for i in integrations:
            i.start(session, store, api)
        yield
        # shutting down with a mission in flight: stop it so the drone returns and lands, rather than leave it to
        # the next start's recovery
        busy = runner.busy_mission
        if busy is not None:
            session.cancel(busy)
            await run_in_threadpool(runner.wait_idle, settings.shutdown_wait_s)
        for i in integrations:  # after the mission's last events, so they are published too
            await run_in_threadpool(i.stop)
        # on devices: land, stop and disarm; release the station and cameras
        await run_in_threadpool(session.close)

    app = _FlexiFlyApp(
        title="FlexiFly",
        version=flexifly.__version__,
        description=(
            "Ask a smart space a question; it zooms in with cameras and a reconfigurable drone.\n\n"
            "POST requests need `Authorization: Bearer <token>` (`flexifly token` makes one). GET requests are open "
            "to loopback clients and need the token from elsewhere (in the header only; a browser reads the event "
            "stream with fetch). Wrong tokens put the client on a back-off (429, Retry-After). "
            "One mission runs at a time: a command while one runs answers 409. The schema is at /openapi.json "
            "(no /docs page: it would load Swagger from a CDN)."
        ),
        responses=_ERRORS,
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
    )
    app.state.runner = runner
    app.state.tokens = tokens
    app.state.settings = settings
    app.state.integrations = integrations
    _handlers(app)
    _routes(app, api)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST"],
            allow_headers=["Authorization", "Content-Type"],
        )
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes)
    app.add_middleware(Guard, settings=settings)
    return app


def _error(
    status: int, code: str, detail: str, headers: dict[str, str] | None = None, **extra: Any
) -> JSONResponse:
    body = ErrorOut(error=code, detail=detail, **extra).model_dump(exclude_none=True)
    headers = dict(headers or {})
    if status == 401:
        headers["WWW-Authenticate"] = 'Bearer realm="flexifly"'
    return JSONResponse(body, status_code=status, headers=headers or None)


def _handlers(app: FastAPI) -> None:
    @app.exception_handler(ApiError)
    async def _api_error(_: Request, exc: ApiError) -> JSONResponse:
        return _error(exc.status, exc.code, exc.detail, exc.headers, mission_id=exc.mission_id)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = []
        for e in exc.errors():
            if e.get("type") == "json_invalid":
                reason = (e.get("ctx") or {}).get("error", "")
                errors.append({"field": "body", "message": f"not valid JSON ({reason})".replace(" ()", "")})
                continue
            loc = [str(p) for p in e.get("loc", ()) if p not in ("body",)]
            errors.append({"field": ".".join(loc) or "body", "message": e.get("msg", "invalid")})
        detail = "; ".join(f"{e['field']}: {e['message']}" for e in errors) or "invalid request"
        return _error(422, "validation_error", detail, errors=errors)

    @app.exception_handler(StarletteHTTPException)
    async def _http(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        codes = {404: "not_found", 405: "method_not_allowed", 400: "bad_request"}
        return _error(exc.status_code, codes.get(exc.status_code, "http_error"), str(exc.detail))

    @app.exception_handler(FlexiFlyError)
    async def _flexifly(_: Request, exc: FlexiFlyError) -> JSONResponse:
        return _error(400, type(exc).__name__, str(exc))

    @app.exception_handler(StoreError)  # damaged pages underneath: say so (the rest of the API keeps working)
    async def _store(_: Request, exc: StoreError) -> JSONResponse:
        return _error(409, "store_damaged", str(exc))

    @app.exception_handler(
        Exception
    )  # the error middleware's answer: JSON, no traceback (that goes to the log)
    async def _internal(_: Request, exc: Exception) -> JSONResponse:
        log.error("internal error: %s: %s", type(exc).__name__, exc)
        return _error(
            500, "internal", f"internal error ({type(exc).__name__}); the server log has the details"
        )


class _Api:
    """The request handlers' shared state and logic (kept out of the route functions so they stay one-liners)."""

    def __init__(
        self,
        session: AssistantSession,
        store: Store,
        tokens: TokenStore,
        runner: MissionRunner,
        settings: WebSettings,
        backoff: Backoff,
    ) -> None:
        self.session, self.store, self.tokens, self.runner, self.settings = (
            session,
            store,
            tokens,
            runner,
            settings,
        )
        self.backoff = backoff
        self._life = threading.Lock()  # answer and cancel move a mission on one at a time
        self._plan_size: tuple[int, int] | None = None

    # -- authentication ------------------------------------------------------------------------------------------
    def check_token(self, authorization: str | None, client_host: str | None) -> None:
        """The bearer token in the ``Authorization`` header (only there: a token in a URL lands in access logs),
        checked unless the client is on its back-off (429)."""
        token = _bearer(authorization)
        if token is None:
            raise ApiError(
                401, "unauthorized", "this request needs 'Authorization: Bearer <token>' (flexifly token)"
            )
        client = client_host or "?"
        wait = self.backoff.retry_after_s(client)
        if wait > 0:
            raise ApiError(
                429,
                "too_many_attempts",
                f"too many wrong tokens from this client; try again in {wait} s",
                headers={"Retry-After": str(wait)},
            )
        if not token or self.tokens.verify(token) is None:
            self.backoff.failed(client)
            raise ApiError(401, "invalid_token", "the token is not valid (unknown, revoked or malformed)")
        self.backoff.succeeded(client)

    def check_read(self, client_host: str | None, authorization: str | None) -> None:
        if self.settings.open_loopback_reads and is_loopback(client_host):
            return
        self.check_token(authorization, client_host)

    # -- missions ------------------------------------------------------------------------------------------------
    def mission(self, mission_id: str) -> MissionRecord:
        try:
            return self.store.get_mission(mission_id)
        except FlexiFlyError:
            raise ApiError(404, "not_found", f"no mission '{mission_id}'") from None

    def accepted(self, mission_id: str) -> Accepted:
        rec = self.mission(mission_id)
        return Accepted(
            mission_id=mission_id,
            status=rec.status,
            url=f"/api/missions/{mission_id}",
            events_url=f"/api/events/stream?mission_id={mission_id}",
        )

    def submit(
        self, command: str, system: str, answers: list[str] | None = None, mission_id: str | None = None
    ) -> str:
        try:
            return self.runner.submit(
                command, system, answers, mission_id, wait_s=self.settings.submit_wait_s
            )
        except BusyError as exc:
            raise ApiError(409, "busy", str(exc), mission_id=exc.mission_id) from None
        except SubmitError as exc:
            raise ApiError(400, "rejected", str(exc)) from None

    def answers_of(self, mission_id: str) -> list[str]:
        """Clarification answers given so far (stored as command events, so they survive a restart)."""
        answers: list[str] = []
        for e in self._all_events(mission_id):
            if e.kind is EventKind.COMMAND and isinstance(e.data.get("answers"), list):
                answers = [str(a) for a in e.data["answers"]]
        return answers

    def question_of(self, rec: MissionRecord, events: list[Event]) -> dict[str, Any] | None:
        if rec.status is not MissionStatus.NEEDS_CLARIFICATION:
            return None
        q = (rec.result or {}).get("question")
        if isinstance(q, dict):
            return q
        asked = [e.data for e in events if e.kind is EventKind.QUESTION]
        return asked[-1] if asked else None

    def answer(self, mission_id: str, answer: str) -> str:
        """Resume a mission waiting for an answer. Under the lock ``cancel`` takes, and it returns only once the
        session has claimed the mission (``running``), so a cancel after it reaches the running mission."""
        with self._life:
            return self._answer(mission_id, answer)

    def _answer(self, mission_id: str, answer: str) -> str:
        rec = self.mission(mission_id)
        if rec.status is not MissionStatus.NEEDS_CLARIFICATION:
            raise ApiError(
                409, "not_waiting", f"mission '{mission_id}' is {rec.status.value}, not waiting for an answer"
            )
        question = self.question_of(rec, self._all_events(mission_id)) or {}
        numbers = [
            o["number"]
            for o in question.get("options", [])
            if isinstance(o, dict) and isinstance(o.get("number"), int)
        ]
        if answer.isdigit() and numbers and int(answer) not in numbers:
            raise ApiError(
                422,
                "validation_error",
                f"answer: {answer} is not one of the options {min(numbers)}-{max(numbers)}",
            )
        problem = answer_problem(rec.plan, question or None, answer)
        if problem is not None:  # a second chance: the mission keeps waiting for an answer that matches
            raise ApiError(422, "unmatched_answer", f"answer: {problem}", mission_id=mission_id)
        if self.runner.is_busy():
            raise ApiError(
                409, "busy", "the drone is busy with another mission", mission_id=self.runner.busy_mission
            )
        answers = [*self.answers_of(mission_id), answer]
        self.store.add_event(
            Event(mission_id, EventKind.COMMAND, {"answer": answer, "answers": answers}, self._now_s())
        )
        system = str((rec.result or {}).get("system") or "flexifly")
        return self.submit(rec.command, system, answers, mission_id)

    def cancel(self, mission_id: str) -> CancelOut:
        """Stop a mission: either the cancel wins (the mission ends ``cancelled``) or it is refused with 409."""
        with self._life:
            return self._cancel(mission_id)

    def _cancel(self, mission_id: str) -> CancelOut:
        rec = self.mission(mission_id)
        if rec.status in FINAL:
            raise ApiError(409, "finished", f"mission '{mission_id}' is already {rec.status.value}")
        if self.runner.busy_mission == mission_id:
            if not self.session.cancel(mission_id):
                rec = self.mission(mission_id)
                raise ApiError(
                    409,
                    "finished" if rec.status in FINAL else "settled",
                    f"mission '{mission_id}' is {rec.status.value}: its answer is out and the drone is on its way "
                    "back, too late to cancel"
                    if rec.status not in FINAL
                    else f"mission '{mission_id}' is already {rec.status.value}",
                    mission_id=mission_id,
                )
            return CancelOut(mission_id=mission_id, cancelled=True, status=self.mission(mission_id).status)
        if rec.status is not MissionStatus.NEEDS_CLARIFICATION:  # running in another process (or just ending)
            raise ApiError(
                409, "not_here", f"mission '{mission_id}' is {rec.status.value} but not run by this server"
            )
        # waiting for an answer: nothing flies, so cancelling is a change of state only (checked in the store,
        # so an answer from elsewhere that came first makes this 409)
        try:
            rec = self.store.update_mission(mission_id, status=MissionStatus.CANCELLED)
        except MissionTransitionError as exc:
            raise ApiError(409, "finished", str(exc), mission_id=mission_id) from None
        self.store.add_event(
            Event(mission_id, EventKind.STATUS, {"status": MissionStatus.CANCELLED.value}, self._now_s())
        )
        return CancelOut(mission_id=mission_id, cancelled=True, status=rec.status)

    def _now_s(self) -> float:
        """Simulated (or mission) time now, s: what the session's own events carry."""
        return float(self.session.state().sim_time_s)

    def _all_events(self, mission_id: str) -> list[Event]:
        out: list[Event] = []
        after = 0
        while True:
            chunk = self.store.events(mission_id, after_seq=after, limit=1000)
            out.extend(chunk)
            if len(chunk) < 1000:
                return out
            after = chunk[-1].seq

    def detail(self, mission_id: str) -> MissionDetail:
        rec = self.mission(mission_id)
        events = self._all_events(mission_id)
        last: dict[EventKind, dict[str, Any]] = {}
        readings: list[dict[str, Any]] = []
        swaps: list[dict[str, Any]] = []
        track: list[TrackPoint] = []
        for e in events:
            last[e.kind] = e.data
            if e.kind is EventKind.READING:
                readings.append({**e.data, "sim_time_s": e.sim_time_s})
            elif e.kind is EventKind.SWAP:
                swaps.append({**e.data, "sim_time_s": e.sim_time_s})
            elif e.kind is EventKind.DRONE and _num(e.data.get("x_m")) and _num(e.data.get("y_m")):
                z = e.data.get("z_m")
                track.append(
                    TrackPoint(
                        x_m=e.data["x_m"], y_m=e.data["y_m"], z_m=z if _num(z) else None, t_s=e.sim_time_s
                    )
                )
        listed = getattr(self.store, "images", None)  # SqliteStore lists a mission's images
        images = [
            ImageRef(id=i, name=n, url=f"/api/images/{i}") for i, n in (listed(mission_id) if listed else [])
        ]
        summary = MissionSummary.of(rec)
        return MissionDetail(
            **summary.model_dump(),
            plan=rec.plan,
            result=rec.result,
            question=self.question_of(rec, events),
            answers=self.answers_of(mission_id),
            perception=last.get(EventKind.PERCEPTION),
            route=last.get(EventKind.MISSION_PLANNED),
            readings=readings,
            swaps=swaps,
            track=track,
            images=images,
            events=len(events),
            last_seq=events[-1].seq if events else 0,
        )

    # -- views ---------------------------------------------------------------------------------------------------
    def map(self) -> MapOut:
        """Geometry of the space as it is now (a simulated session stages a new trial per command) and the
        metre -> pixel mapping of the plan image (its size is measured once)."""
        plan = getattr(getattr(self.session, "space", None), "plan", None)
        if plan is None:
            from flexifly.world.plan import FloorPlan
            from flexifly.world.scenario import load_scenario

            plan = FloorPlan.from_scenario(load_scenario(self.session.state().scenario))
        # the people where they are: the simulator's truth, for the person watching a simulation (none on devices)
        world = getattr(getattr(self.session, "stager", None), "world", None)
        people = list(world.scenario.people) if world is not None else []
        sc = plan
        b = sc.bounds
        if self._plan_size is None:
            self._plan_size = png_size(self.session.render_plan_png(None))
        width, height = self._plan_size
        scale = (height - 2 * PLAN_MARGIN_PX) / (b.y1 - b.y0)
        return MapOut(
            scenario=sc.name,
            width_px=width,
            height_px=height,
            x0_m=b.x0,
            y0_m=b.y0,
            x1_m=b.x1,
            y1_m=b.y1,
            scale_px_per_m=scale,
            margin_px=PLAN_MARGIN_PX,
            rooms=[{"id": r.id, "box": list(r.box)} for r in sc.rooms],
            furniture=[
                {
                    "id": f.id,
                    "kind": f.kind,
                    "name": item_name(f, sc.furniture),  # as answers call it: "chair 6", "sofa"
                    "box": [f.rect.x0, f.rect.y0, f.rect.x1, f.rect.y1],
                }
                for f in sc.furniture
            ],
            people=[{"id": p.id, "x_m": p.at[0], "y_m": p.at[1], "posture": p.posture} for p in people],
            station=(
                {"x_m": sc.station.at[0], "y_m": sc.station.at[1], "pad": sc.station.pad}
                if sc.station is not None
                else None
            ),
            cameras=[{"id": c.id, "x_m": c.at[0], "y_m": c.at[1]} for c in sc.cameras],
        )

    def camera_png(self, camera_id: str) -> bytes:
        ids = list(self.session.camera_ids)
        if camera_id not in ids:
            raise ApiError(404, "not_found", f"no camera '{camera_id}'; cameras: {', '.join(ids)}")
        return self.session.snapshot_png(camera_id)

    def image_png(self, image_id: str) -> bytes:
        try:
            return self.store.get_image(image_id)
        except FlexiFlyError:
            raise ApiError(404, "not_found", f"no image '{image_id}'") from None

    # -- streams -------------------------------------------------------------------------------------------------
    async def tail(
        self, after: int, mission_id: str | None, follow: bool, is_gone: Any = None
    ) -> AsyncIterator[list[Event]]:
        """Batches of events newer than ``after``; with ``follow`` keeps waiting for more until ``is_gone()``."""
        while True:
            batch = await run_in_threadpool(self.store.events, mission_id, after, 200)
            if batch:
                after = batch[-1].seq
                yield batch
                continue
            if not follow or (is_gone is not None and await is_gone()):
                return
            yield []
            await asyncio.sleep(self.settings.stream_poll_s)


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def png_size(png: bytes) -> tuple[int, int]:
    """(width, height) in pixels from a PNG's IHDR chunk."""
    if len(png) < 24 or png[:8] != b"\x89PNG\r\n\x1a\n":
        raise FlexiFlyError("the plan image is not a PNG")
    w, h = struct.unpack(">II", png[16:24])
    return int(w), int(h)


def _png(data: bytes) -> Response:
    return Response(content=data, media_type=_PNG, headers={"Cache-Control": "no-store"})


def _sse(e: Event) -> str:
    return f"id: {e.seq}\nevent: {e.kind.value}\ndata: {json.dumps(EventOut.of(e).model_dump())}\n\n"


def _routes(app: FastAPI, api: _Api) -> None:
    def write(request: Request) -> None:
        api.check_token(request.headers.get("authorization"), request.client.host if request.client else None)

    def read(request: Request) -> None:
        api.check_read(request.client.host if request.client else None, request.headers.get("authorization"))

    W = [Depends(write)]
    R = [Depends(read)]

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})

    @app.get("/api/health", response_model=HealthOut, tags=["system"])
    def health() -> HealthOut:
        """Liveness: always open (no data in it beyond the scenario name and whether a mission runs)."""
        state = api.session.state()
        return HealthOut(
            status="ok",
            version=flexifly.__version__,
            scenario=state.scenario,
            busy_mission=api.runner.busy_mission,
            auth="POST needs a bearer token; GET is open on loopback"
            if api.settings.open_loopback_reads
            else "every request except /api/health needs a bearer token",
        )

    @app.get("/api/state", dependencies=R, tags=["system"])
    def state() -> dict[str, Any]:
        """Drone pose (world frame, m), battery, module, station rack, simulated time, running mission."""
        s = api.session.state()
        bridges = {k: v for i in app.state.integrations for k, v in i.status().items()}
        return {**s.model_dump(mode="json"), "busy_mission": api.runner.busy_mission or s.busy_mission} | (
            {"integrations": bridges} if bridges else {}
        )

    @app.get("/api/map", response_model=MapOut, dependencies=R, tags=["views"])
    def map_() -> MapOut:
        """The scenario's geometry and how world metres map to plan pixels (to draw on /api/plan.png)."""
        return api.map()

    @app.get("/api/plan.png", dependencies=R, tags=["views"], response_class=Response)
    def plan_png(mission_id: str | None = Query(None, max_length=64)) -> Response:
        """The floor plan (PNG), with a mission's candidates and route when ``mission_id`` is given."""
        if mission_id is not None:
            api.mission(mission_id)
        return _png(api.session.render_plan_png(mission_id))

    @app.get("/api/cameras", response_model=CamerasOut, dependencies=R, tags=["views"])
    def cameras() -> CamerasOut:
        return CamerasOut(cameras=list(api.session.camera_ids))

    @app.get("/api/cameras/{camera_id}.png", dependencies=R, tags=["views"], response_class=Response)
    def camera_png(camera_id: str) -> Response:
        """The camera's current view (PNG)."""
        return _png(api.camera_png(camera_id))

    @app.get("/api/images/{image_id}", dependencies=R, tags=["missions"], response_class=Response)
    def image(image_id: str) -> Response:
        """An image a mission stored (crops, drone camera frames, maps)."""
        return _png(api.image_png(image_id))

    @app.post("/api/commands", status_code=202, response_model=Accepted, dependencies=W, tags=["missions"])
    def submit(body: CommandIn) -> Accepted:
        """Start a command. Answers once the mission exists; follow it with its events. 409 while one runs."""
        return api.accepted(api.submit(body.command, body.system))

    @app.get("/api/missions", response_model=MissionsOut, dependencies=R, tags=["missions"])
    def missions(
        limit: int = Query(50, ge=1, le=500), offset: int = Query(0, ge=0, le=MAX_QUERY_INT)
    ) -> MissionsOut:
        """History, newest first."""
        last = getattr(api.store, "last_seq", None)
        return MissionsOut(
            missions=[MissionSummary.of(r) for r in api.store.list_missions(limit, offset)],
            last_seq=last() if last else 0,
        )

    @app.get("/api/missions/{mission_id}", response_model=MissionDetail, dependencies=R, tags=["missions"])
    def mission(mission_id: str) -> MissionDetail:
        """One mission: plan, question, regions and candidates, route, readings, swaps, track, images, answer."""
        return api.detail(mission_id)

    @app.post(
        "/api/missions/{mission_id}/answer",
        status_code=202,
        response_model=Accepted,
        dependencies=W,
        tags=["missions"],
    )
    def answer(mission_id: str, body: AnswerIn) -> Accepted:
        """Answer the mission's clarification question (an option number or a phrase); the mission continues."""
        return api.accepted(api.answer(mission_id, body.answer))

    @app.post(
        "/api/missions/{mission_id}/cancel", response_model=CancelOut, dependencies=W, tags=["missions"]
    )
    def cancel(mission_id: str) -> CancelOut:
        """Stop a mission: a flying drone returns to the station and lands; a pending question is dropped."""
        return api.cancel(mission_id)

    @app.get("/api/missions/{mission_id}/events", response_model=EventsOut, dependencies=R, tags=["events"])
    def mission_events(
        mission_id: str,
        after: int = Query(0, ge=0, le=MAX_QUERY_INT),
        limit: int = Query(1000, ge=1, le=5000),
    ) -> EventsOut:
        api.mission(mission_id)
        evs = api.store.events(mission_id, after_seq=after, limit=limit)
        return EventsOut(events=[EventOut.of(e) for e in evs], last_seq=evs[-1].seq if evs else after)

    @app.get("/api/events", response_model=EventsOut, dependencies=R, tags=["events"])
    def events(
        after: int = Query(0, ge=0, le=MAX_QUERY_INT),
        mission_id: str | None = Query(None, max_length=64),
        limit: int = Query(1000, ge=1, le=5000),
    ) -> EventsOut:
        """Stored events newer than ``after`` (all missions, or one)."""
        evs = api.store.events(mission_id, after_seq=after, limit=limit)
        return EventsOut(events=[EventOut.of(e) for e in evs], last_seq=evs[-1].seq if evs else after)

    @app.get("/api/events/stream", dependencies=R, tags=["events"], response_class=StreamingResponse)
    async def stream(
        request: Request,
        after: int = Query(0, ge=0, le=MAX_QUERY_INT),
        mission_id: str | None = Query(None, max_length=64),
        follow: bool = Query(True, description="keep the stream open for new events"),
    ) -> StreamingResponse:
        """Server-sent events (``text/event-stream``): every stored event after ``after`` (or ``Last-Event-ID``),
        then each new one as it happens. ``id`` is the event's seq, ``event`` its kind, ``data`` the JSON event."""
        last_id = request.headers.get("last-event-id", "").strip()
        if last_id and not _SEQ_HEADER.fullmatch(last_id):
            raise ApiError(
                400,
                "bad_request",
                f"Last-Event-ID must be an event seq (up to 16 digits 0-9), got '{last_id[:40]}'",
            )
        start = max(after, int(last_id) if last_id else 0)

        async def body() -> AsyncIterator[str]:
            yield "retry: 1000\n\n"
            idle = 0.0
            try:
                async for batch in api.tail(start, mission_id, follow, request.is_disconnected):
                    if batch:
                        idle = 0.0
                        for e in batch:
                            yield _sse(e)
                    else:
                        idle += api.settings.stream_poll_s
                        if idle >= api.settings.heartbeat_s:
                            idle = 0.0
                            yield ": keep-alive\n\n"
            except StoreError as exc:  # the stream ends with a last event saying why
                yield f"event: store_damaged\ndata: {json.dumps({'error': 'store_damaged', 'detail': str(exc)})}\n\n"

        return StreamingResponse(
            body(),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"},
        )

    @app.websocket("/api/ws")
    async def ws(
        websocket: WebSocket,
        after: int = Query(0, ge=0, le=MAX_QUERY_INT),
        mission_id: str | None = Query(None, max_length=64),
    ) -> None:
        """WebSocket: the same events as JSON messages (``EventOut``). Auth as GET, by the ``Authorization`` header
        only (a program; the page reads the event stream with fetch). The ``Origin`` must be this server's."""
        try:
            host = websocket.client.host if websocket.client else None
            await run_in_threadpool(api.check_read, host, websocket.headers.get("authorization"))
        except ApiError as exc:
            code = {401: 4401, 429: 4429}.get(exc.status, 4403)
            await websocket.close(code=code, reason=exc.detail[:120])
            return
        await websocket.accept()
        closed = asyncio.Event()

        async def watch() -> None:  # the client sends nothing; a receive returns only when it goes away
            try:
                while (await websocket.receive())["type"] != "websocket.disconnect":
                    pass
            finally:
                closed.set()

        watcher = asyncio.create_task(watch())

        async def gone() -> bool:
            return closed.is_set()

        try:
            async for batch in api.tail(after, mission_id, True, gone):
                for e in batch:
                    await websocket.send_json(EventOut.of(e).model_dump())
        except (WebSocketDisconnect, RuntimeError):
            pass
        except StoreError as exc:
            await websocket.close(code=1011, reason=str(exc)[:120])
        finally:
            watcher.cancel()


__all__ = ["ApiError", "WebSettings", "create_app", "is_loopback"]
