"""turnout-contact: static wheel-rail contact in the switch panel of a railway turnout.

The stock rail sits on a rubber pad while the switch rail rests rigidly on the
slide baseplate, so under a wheel the stock rail sinks relative to the switch
rail. This package finds the rigid contact points on both rails, decides which
actually touch (Winkler stock rail, ANALYN normal contact) and shares the load
between them, with the relative motion considered or ignored.

Units inside the package: mm, N, MPa; section position in m; yaw in mrad.
"""
from __future__ import annotations

__version__ = "0.1.0"

from .errors import (InputError, NoContactError, ProfileFileError, TableFileError, TableMismatchError,
                     TurnoutContactError)
from .foundation import WinklerFoundation
from .model import ContactModel, Material, solve
from .solution import ContactResult, RailTotal, Solution
from .wheelset import PlainRail, Track, Wheelset

__all__ = [
    "__version__", "ContactModel", "Material", "solve", "Solution", "ContactResult", "RailTotal",
    "WinklerFoundation", "Wheelset", "Track", "PlainRail",
    "InputError", "NoContactError", "ProfileFileError", "TableFileError", "TableMismatchError",
    "TurnoutContactError",
]
