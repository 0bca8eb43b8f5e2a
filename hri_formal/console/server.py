"""The console's web server: the page, the HTTP API and the live event stream (Starlette).

Routes (every one behind the token check of :class:`~hri_formal.console.access.Access`):

==========================  =================================================================
``GET /``                   the page (``static/index.html``; two more fixed static files)
``GET /api/scenario``       the workspace, robots and goals (what does not change)
``GET /api/state``          the live view: robots, trust, workload, pairing, events, open
                            requests, ``paused``, ``speed``, ``done`` and ``done_reason``
``GET /api/requests``       the open operator requests
``GET /api/stream``         server-sent events every 80 ms: ``state`` when the view changed,
                            else a small ``tick``
``POST /api/claim``         become the operator (200 with a key) or learn you are a viewer (409)
``POST /api/release``       give the operator role up
``POST /api/answer``        answer a request (operator only)
``POST /api/trust``         report your trust in a robot (operator only)
``POST /api/control``       pause, resume, step, speed (operator only)
==========================  =================================================================

Errors are JSON ``{"error": message, "field": name}`` with a 4xx status. POST bodies
must be ``application/json`` (so another web site cannot post to the console without a
CORS preflight, which the server does not grant), and a loopback console accepts only
loopback ``Host`` names (against DNS rebinding). The server reads
and writes no file but its own outputs: the static files are a fixed list, and no request
names a path.
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Awaitable, Callable, Sequence
from importlib import resources
from typing import Any

from sse_starlette.sse import EventSourceResponse
from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from hri_formal.console.access import Access
from hri_formal.console.api import (
    MAX_BODY,
    AnswerBody,
    BadRequest,
    ControlBody,
    TrustBody,
    parse_body,
)
from hri_formal.console.runner import MissionRunner

__all__ = ["STATIC_FILES", "TICK_SECONDS", "LOOPBACK_HOSTS", "create_app"]

#: The only files the server serves: URL path -> (package file, media type).
STATIC_FILES = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/static/console.js": ("console.js", "text/javascript; charset=utf-8"),
    "/static/console.css": ("console.css", "text/css; charset=utf-8"),
}
#: Host names accepted on a loopback console (the ``Host`` header, against DNS rebinding).
LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")
#: Interval of the event stream's messages (12.5 Hz, so at least 10 Hz with some slack).
TICK_SECONDS = 0.08
_COOKIE = "hri_operator"
_TOKEN_COOKIE = "hri_token"
_SECURITY_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "no-referrer",
    "Content-Security-Policy": "default-src 'self'; img-src 'self' data:; "
    "style-src 'self'; script-src 'self'; connect-src 'self'; frame-ancestors 'none'",
    "Cache-Control": "no-store",
}


def _static(name: str) -> bytes:
    return resources.files("hri_formal.console").joinpath("static", name).read_bytes()


def _error(exc: BadRequest) -> JSONResponse:
    return JSONResponse(exc.to_json(), status_code=exc.status, headers=_SECURITY_HEADERS)


def _json(data: Any, status: int = 200) -> JSONResponse:
    return JSONResponse(data, status_code=status, headers=_SECURITY_HEADERS)


def _token(request: Request) -> str | None:
    auth = request.headers.get("authorization", "")
    if auth.lower().startswith("bearer "):
        return auth[7:].strip()
    return (
        request.headers.get("x-token")
        or request.query_params.get("token")
        or request.cookies.get(_TOKEN_COOKIE)
    )


def _key(request: Request) -> str | None:
    return (
        request.headers.get("x-operator-key")
        or request.query_params.get("key")
        or request.cookies.get(_COOKIE)
    )


async def _read_body(request: Request) -> bytes:
    length = request.headers.get("content-length")
    if length is not None:
        if not length.isdigit():
            raise BadRequest("bad Content-Length", "Content-Length")
        if int(length) > MAX_BODY:
            raise BadRequest(f"the body is larger than {MAX_BODY} bytes", None, 413)
    chunks: list[bytes] = []
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > MAX_BODY:
            raise BadRequest(f"the body is larger than {MAX_BODY} bytes", None, 413)
        chunks.append(chunk)
    return b"".join(chunks)


Handler = Callable[[Request], Awaitable[Response]]


def create_app(
    runner: MissionRunner, access: Access, allowed_hosts: Sequence[str] | None = None
) -> Starlette:
    """Return the ASGI application of a console.

    Parameters
    ----------
    runner : MissionRunner
        The mission and its worker thread.
    access : Access
        The token and the operator claim.
    allowed_hosts : sequence of str, optional
        Host names the ``Host`` header may carry (default: the loopback names), against
        DNS rebinding; ``["*"]`` accepts any (with a token, off loopback).
    """

    def guarded(handler: Handler, operator: bool = False, body: bool = False) -> Handler:
        async def endpoint(request: Request) -> Response:
            if not access.token_ok(_token(request)):
                return _error(BadRequest("a valid token is required", "token", 403))
            try:
                if operator and not access.is_operator(_key(request)):
                    raise BadRequest(
                        "read-only: another client is the operator (POST /api/claim first)",
                        "X-Operator-Key",
                        403,
                    )
                if body:
                    kind = request.headers.get("content-type", "").split(";")[0].strip()
                    if kind != "application/json":
                        raise BadRequest("the body must be application/json", "Content-Type", 415)
                return await handler(request)
            except BadRequest as exc:
                return _error(exc)

        return endpoint

    async def static(request: Request) -> Response:
        name, media = STATIC_FILES[request.url.path]
        response = Response(_static(name), media_type=media, headers=_SECURITY_HEADERS)
        if access.token is not None and request.url.path == "/":
            # the page's own files and its event stream then carry the token as a cookie
            response.set_cookie(_TOKEN_COOKIE, access.token, httponly=True, samesite="strict")
        return response

    async def scenario(request: Request) -> Response:
        return _json(runner.scenario_json())

    async def state(request: Request) -> Response:
        return _json(runner.state_json())

    async def requests_(request: Request) -> Response:
        return _json(runner.requests_json())

    async def claim(request: Request) -> Response:
        key = access.claim(_key(request))
        if key is None:
            return _json({"role": "viewer", "error": "another client is the operator"}, 409)
        response = _json({"role": "operator", "key": key})
        response.set_cookie(_COOKIE, key, httponly=True, samesite="strict")
        return response

    async def release(request: Request) -> Response:
        return _json({"released": access.release(_key(request))})

    async def answer(request: Request) -> Response:
        parsed = parse_body(await _read_body(request), AnswerBody)
        req = await asyncio.to_thread(runner.submit_answer, parsed)
        return _json({"ok": True, "request": req.id, "kind": req.kind})

    async def trust(request: Request) -> Response:
        parsed = parse_body(await _read_body(request), TrustBody)
        runner.report_trust(parsed.robot, float(parsed.trust))
        return _json({"ok": True, "robot": parsed.robot, "trust": float(parsed.trust)})

    async def control(request: Request) -> Response:
        parsed = parse_body(await _read_body(request), ControlBody)
        return _json(runner.control(parsed.action, parsed.speed))

    async def stream(request: Request) -> Response:
        operator = access.stream_opened(_key(request))

        async def events() -> AsyncIterator[dict[str, str]]:
            seen = -1
            loop = asyncio.get_running_loop()
            due = loop.time()
            try:
                while True:
                    version = runner.version
                    if version != seen:
                        seen = version
                        yield {"event": "state", "data": json.dumps(runner.state_json())}
                    else:
                        yield {"event": "tick", "data": json.dumps(runner.tick_json())}
                    due = max(due + TICK_SECONDS, loop.time())  # a fixed rate, no drift
                    await asyncio.sleep(due - loop.time())
            finally:
                if operator:
                    access.stream_closed()

        return EventSourceResponse(events(), headers=_SECURITY_HEADERS, ping=15)

    routes = [Route(path, guarded(static), methods=["GET"]) for path in STATIC_FILES]
    routes += [
        Route("/api/scenario", guarded(scenario), methods=["GET"]),
        Route("/api/state", guarded(state), methods=["GET"]),
        Route("/api/requests", guarded(requests_), methods=["GET"]),
        Route("/api/stream", guarded(stream), methods=["GET"]),
        Route("/api/claim", guarded(claim, body=True), methods=["POST"]),
        Route("/api/release", guarded(release), methods=["POST"]),
        Route("/api/answer", guarded(answer, operator=True, body=True), methods=["POST"]),
        Route("/api/trust", guarded(trust, operator=True, body=True), methods=["POST"]),
        Route("/api/control", guarded(control, operator=True, body=True), methods=["POST"]),
    ]
    hosts = list(allowed_hosts) if allowed_hosts is not None else list(LOOPBACK_HOSTS)
    return Starlette(
        routes=routes, middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=hosts)]
    )
