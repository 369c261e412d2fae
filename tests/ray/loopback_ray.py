"""Ray's command line (``ray start ...``), keeping 127.0.0.1 as the nodes' address.

Ray replaces a loopback address with the machine's routable IP so that other machines
can join; the test clusters are all on this machine and must listen on 127.0.0.1 only.
"""

from __future__ import annotations

import sys

import ray._private.services as services
from ray.scripts.scripts import main

services.resolve_ip_for_localhost = lambda host: host

if __name__ == "__main__":
    sys.exit(main())
