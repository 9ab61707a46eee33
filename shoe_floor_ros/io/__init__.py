"""Device transports (UDP on loopback; a serial reader implements the same interface)."""
