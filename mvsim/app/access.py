"""Who may use the app, and what its pages may do in a browser.

On loopback (the default, ``--host 127.0.0.1``) only this machine's users
reach the port: the app serves them as it is. Off loopback it asks for a
token, printed once at start as Jupyter does: a request needs it in the URL
(``?token=...``, then kept in a cookie) or the cookie; anything else gets 401.
Every response carries a Content-Security-Policy (no other site's scripts, no
framing), X-Frame-Options, nosniff and no referrer; the websocket accepts
only the app's own origins.
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets

COOKIE = "mvsim_token"
HEADERS = {
    # NiceGUI's Vue templates compile in the page ('unsafe-eval') and it inlines its start-up script.
    "Content-Security-Policy": "default-src 'self'; script-src 'self' 'unsafe-inline' 'unsafe-eval'; style-src 'self' 'unsafe-inline'; "
                               "img-src 'self' data: blob:; font-src 'self' data:; connect-src 'self' ws: wss:; frame-ancestors 'none'; "
                               "base-uri 'self'; form-action 'self'",
    "X-Frame-Options": "DENY",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
}


def is_loopback(host: str) -> bool:
    """Whether ``host`` serves this machine only (127.0.0.0/8, ::1, localhost)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def origins(host: str, port: int) -> list[str]:
    """The origins a page of this app is served from: the websocket accepts these only."""
    names = {host, "127.0.0.1", "localhost", "[::1]"} if is_loopback(host) or host in ("0.0.0.0", "::") else {host}
    if host in ("0.0.0.0", "::"):
        import socket

        names |= {socket.gethostname(), socket.getfqdn()}
    return sorted(f"{scheme}://{name}:{port}" for name in names for scheme in ("http", "https"))


def new_token() -> str:
    return secrets.token_urlsafe(24)


def install(app, sio, host: str, port: int, token: str | None) -> None:
    """Add the headers, the token check (``token`` None: none) and the websocket's origins to a NiceGUI app."""
    from starlette.middleware.base import BaseHTTPMiddleware
    from starlette.responses import PlainTextResponse

    class Guard(BaseHTTPMiddleware):
        async def dispatch(self, request, call_next):
            given = request.query_params.get("token")
            ok = token is None or any(v is not None and hmac.compare_digest(v, token) for v in (given, request.cookies.get(COOKIE)))
            if not ok:
                response = PlainTextResponse("401: this mvsim-app needs its token (printed when it started): open the URL it printed\n", status_code=401)
            else:
                response = await call_next(request)
                if token is not None and given is not None:
                    response.set_cookie(COOKIE, token, httponly=True, samesite="strict")
            for k, v in HEADERS.items():
                response.headers[k] = v
            return response

    app.add_middleware(Guard)
    sio.eio.cors_allowed_origins = origins(host, port)
