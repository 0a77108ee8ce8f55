"""The plant: Justin in MuJoCo, stepped at 1 kHz (the right-hand block of the paper's Fig. 3)."""

from .plant import Plant, PlantDiverged

__all__ = ["Plant", "PlantDiverged"]
