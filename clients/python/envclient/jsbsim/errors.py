"""The flight's own error (the source's errors are in :mod:`envclient.jsbsim.sources`)."""
from __future__ import annotations


class FlightError(RuntimeError):
    """The flight could not be set up or had to stop."""
