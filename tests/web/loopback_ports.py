"""Which local addresses listen on a port: the check that a server binds loopback only."""
from pathlib import Path

import pytest


def listening_addresses(port: int) -> list[str]:
    """Local addresses listening on ``port`` (Linux /proc/net/tcp{,6})."""
    import ipaddress
    out = []
    for name, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        try:
            lines = Path(name).read_text().splitlines()[1:]
        except OSError:
            pytest.skip("no /proc/net/tcp here")
        for ln in lines:
            parts = ln.split()
            local, state = parts[1], parts[3]
            hexaddr, hexport = local.split(":")
            if state != "0A" or int(hexport, 16) != port:        # 0A = LISTEN
                continue
            raw = bytes.fromhex(hexaddr)
            if v6:
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
                out.append(str(ipaddress.IPv6Address(raw)))
            else:
                out.append(str(ipaddress.IPv4Address(raw[::-1])))
    return out
