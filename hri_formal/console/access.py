"""Who may use the console: the access token, and the one operator among the viewers.

- With a host other than loopback, every request must carry the token printed at start,
  as the ``token`` query parameter, an ``X-Token`` header or ``Authorization: Bearer``.
- One operator at a time: the first page (or script) to ``POST /api/claim`` gets an
  operator key (also set as a cookie for the page); every other client is a viewer and its
  POSTs that act on the mission are refused (403). The operator keeps the role while its
  page is connected; a claim that has been idle (no request, no open event stream) for
  :data:`STALE_SECONDS` lapses, so a closed browser does not lock the console.
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets
import threading
import time

__all__ = ["STALE_SECONDS", "is_loopback", "Access"]

STALE_SECONDS = 15.0


def is_loopback(host: str) -> bool:
    """Return True for a loopback address or ``localhost``."""
    if host in ("localhost", "localhost."):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class Access:
    """The token check and the operator claim.

    Parameters
    ----------
    token : str or None
        Required on every request when given (``None`` on loopback).
    clock : callable
        Seconds, monotonic (for tests).
    """

    def __init__(self, token: str | None = None, clock: object = time.monotonic):
        self.token = token
        self._clock = clock
        self._lock = threading.Lock()
        self._key: str | None = None
        self._seen = 0.0
        self._streams = 0

    @classmethod
    def for_host(cls, host: str) -> Access:
        """Return the access of a server bound to ``host``: a fresh token unless loopback."""
        return cls(None if is_loopback(host) else secrets.token_urlsafe(24))

    def _now(self) -> float:
        return float(self._clock())  # type: ignore[operator]

    def token_ok(self, presented: str | None) -> bool:
        """Return True when no token is required or ``presented`` is the token."""
        if self.token is None:
            return True
        return presented is not None and hmac.compare_digest(presented, self.token)

    def claim(self, presented: str | None) -> str | None:
        """Return the operator key for this client, or None when another operator holds it."""
        with self._lock:
            now = self._now()
            if (
                self._key is not None
                and presented is not None
                and hmac.compare_digest(presented, self._key)
            ):
                self._seen = now
                return self._key
            lapsed = self._streams == 0 and now - self._seen > STALE_SECONDS
            if self._key is None or lapsed:
                self._key = secrets.token_urlsafe(24)
                self._seen = now
                self._streams = 0
                return self._key
            return None

    def is_operator(self, presented: str | None) -> bool:
        """Return True when ``presented`` is the current operator key (and note the visit)."""
        with self._lock:
            ok = (
                self._key is not None
                and presented is not None
                and hmac.compare_digest(presented, self._key)
            )
            if ok:
                self._seen = self._now()
            return ok

    def release(self, presented: str | None) -> bool:
        """Give the operator role up; return True when ``presented`` held it."""
        with self._lock:
            if (
                self._key is not None
                and presented is not None
                and hmac.compare_digest(presented, self._key)
            ):
                self._key = None
                self._streams = 0
                return True
            return False

    def stream_opened(self, presented: str | None) -> bool:
        """Count an operator's event stream as open; return whether it is the operator's."""
        with self._lock:
            ok = (
                self._key is not None
                and presented is not None
                and hmac.compare_digest(presented, self._key)
            )
            if ok:
                self._streams += 1
                self._seen = self._now()
            return ok

    def stream_closed(self) -> None:
        """Count one of the operator's event streams as closed."""
        with self._lock:
            self._streams = max(0, self._streams - 1)
            self._seen = self._now()
