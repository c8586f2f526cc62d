"""The address of a Dask scheduler (``sweep --scheduler``): its form checked before anything
starts, and the scheduler looked for before Dask connects, so that a wrong address is one line
at once rather than Dask's traceback, or a wait of Dask's whole connect timeout.

The form is ``tcp://HOST:PORT`` (``tls://HOST:PORT`` for a cluster with TLS; ``HOST:PORT``
means ``tcp://``): HOST a name or an address (IPv6 in brackets, ``tcp://[::1]:8786``), PORT
from 1 to 65535. Looking for it opens a plain TCP connection to HOST:PORT and closes it; where
nothing listens the system answers at once (connection refused), and a host that does not
answer within ``PROBE_S`` is named as such. An ``inproc://`` address (a cluster started in this
same process, from Python) is handed to Dask as it is.
"""

from __future__ import annotations

import re
import socket

from uavintercept.errors import shown
from uavintercept.experiments.sweep.model import SweepError

SCHEMES = ("tcp", "tls")
PROBE_S = 3.0  # how long a host may take to accept a connection
FORM = "tcp://host:port, e.g. tcp://127.0.0.1:8786"
_ADDRESS = re.compile(
    r"^(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):(?P<port>[0-9]{1,5})$"
)


def in_this_process(address: str) -> bool:
    """Whether ``address`` is that of a cluster in this process (``inproc://``)."""
    return address.startswith("inproc://")


def parse(address: str) -> tuple[str, str, int] | None:
    """(scheme, host, port) of a scheduler address (None for an ``inproc://`` one).

    Raises:
        SweepError: ``--scheduler: must be tcp://host:port ... (got ...)``.
    """
    if in_this_process(address):
        return None
    m = _ADDRESS.match(address) if address.isprintable() else None
    if m is None:
        raise SweepError(f"--scheduler: must be an address {FORM} (got {shown(address)})")
    scheme, host, port = m["scheme"] or "tcp", m["host"], int(m["port"])
    if scheme not in SCHEMES:
        raise SweepError(
            f"--scheduler: the scheme must be {' or '.join(SCHEMES)} ({FORM}; got {shown(address)})"
        )
    if not 1 <= port <= 65535:
        raise SweepError(f"--scheduler: the port must be from 1 to 65535 (got {shown(address)})")
    return scheme, host.strip("[]"), port


def look_for(address: str) -> None:
    """Check that something accepts connections at ``address`` (within ``PROBE_S``).

    Raises:
        SweepError: the host is unknown, nothing listens there, or no answer in time.
    """
    parts = parse(address)
    if parts is None:
        return
    _, host, port = parts
    try:
        with socket.create_connection((host, port), timeout=PROBE_S):
            pass
    except socket.gaierror as err:
        raise SweepError(
            f"--scheduler {address}: the host {host!r} is not known ({err.strerror})"
        ) from None
    except ConnectionRefusedError:
        raise SweepError(
            f"--scheduler {address}: nothing listens there (connection refused); start a "
            f"scheduler with `dask scheduler --port {port}`, or leave out --scheduler to run "
            "on this machine's cores"
        ) from None
    except TimeoutError:
        raise SweepError(
            f"--scheduler {address}: no answer within {PROBE_S:g} s (is the host up, and "
            "the port open?)"
        ) from None
    except OSError as err:
        raise SweepError(f"--scheduler {address}: cannot connect ({err.strerror or err})") from None
