"""Is a YARP name server configured, and does it answer? (without scanning the network)

With no name server configured, YARP's clients run "anonymous" (``checkNetwork`` says
yes) and ``yarp detect`` polls a multicast group: look at the configuration first.
"""

from __future__ import annotations

from typing import Any

from vbench.api import ComponentError

LOCAL_HOSTS = ("127.0.0.1", "localhost")


def configured_server(yarp: Any) -> tuple[str, int] | None:
    """The (host, port) of the configured name server, or None if there is none."""
    contact = yarp.Network.getNameServerContact()
    if not contact.isValid():
        return None
    return str(contact.getHost()), int(contact.getPort())


def require_name_server(yarp: Any, timeout_s: float) -> None:
    """ComponentError unless a name server is configured and answers within ``timeout_s``."""
    server = configured_server(yarp)
    if server is None:
        raise ComponentError("no YARP name server is configured for this user: run "
                             "`yarp conf HOST PORT` (`vbench icub sim` sets up one on "
                             "127.0.0.1)")
    if not yarp.Network.checkNetwork(timeout_s):
        host, port = server
        raise ComponentError(f"the YARP name server {host}:{port} does not answer (is "
                             f"yarpserver running? `vbench icub sim` starts one)")


def name_server_answers(yarp: Any, timeout_s: float) -> bool:
    """Whether the configured name server answers within ``timeout_s``."""
    return bool(yarp.Network.checkNetwork(timeout_s))
