"""Who can reach the app: this machine only, or anyone on the network."""

from __future__ import annotations

import ipaddress


def loopback(host: str) -> bool:
    """Whether ``host`` is reachable from this machine only."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name: it may resolve to anything
        return False


def network_warning(host: str) -> str:
    """What a user serving beyond this machine must know."""
    return (
        f"warning: serving on {host}, beyond this machine: anyone who can reach this address can drive the robot "
        "and change its settings (the default, 127.0.0.1, serves this machine only)"
    )
