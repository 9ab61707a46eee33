"""Malformed input messages: counted, the first few logged, dropped; never a crashed callback."""

from __future__ import annotations

from typing import Any

#: what decoding a message of the right type but with bad content raises (msgconv helpers)
DECODE_ERRORS: tuple[type[Exception], ...] = (AttributeError, TypeError, ValueError, IndexError)


class MalformedInput:
    """Per-node tally of dropped messages; ``/diagnostics`` reports ``count`` and ``last_error``."""

    def __init__(self, logger: Any, log_first: int = 5) -> None:
        self._logger = logger
        self._log_first = log_first
        self.count = 0
        self.last_error = ""

    def drop(self, topic: str, exc: Exception) -> None:
        self.count += 1
        self.last_error = f"{topic}: {exc}"
        if self.count <= self._log_first:
            self._logger.warning(f"malformed {topic} message dropped: {exc}")
