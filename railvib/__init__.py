"""railvib: frequency-domain model of train-induced ground vibration (Auersch 2022).

The public API is re-exported here; the modules behind it are one per physical part.
"""

from .vehicle import Vehicle

__all__ = ["Vehicle"]
__version__ = "0.1.0"
