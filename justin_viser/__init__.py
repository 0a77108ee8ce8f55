"""justin-viser: Rollin' Justin under whole-body impedance control (Dietrich, Wimboeck, Albu-Schaeffer, IROS 2011)."""

from .simulation import Simulation

__all__ = ["Simulation"]
