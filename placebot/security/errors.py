"""Errors of the security configuration and of the certificates."""

from __future__ import annotations

from placebot.errors import PlacebotError


class SecurityError(PlacebotError):
    """A bad ``[security]`` setting, a missing certificate or key, or an insecure set-up refused."""
