"""The one error type every decoder raises; ``reason`` is a short counter key for diagnostics."""

from __future__ import annotations


class ProtocolError(ValueError):
    """A datagram that cannot be decoded. ``reason`` names the counter it is counted under."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
