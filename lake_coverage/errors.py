"""Errors the core raises for bad input; each message says what was wrong and where."""


class LakeCoverageError(Exception):
    """Base of every error caused by the user's input (a file, a start cell, a message)."""


class MapLoadError(LakeCoverageError):
    """A map file (YAML or image) could not be read or is not a valid map."""


class PlanningInputError(LakeCoverageError):
    """The map or the start given to a planner cannot be planned on."""


class NoSweepableWater(PlanningInputError):
    """The map has water, but the boat can sweep none of it (no whole tool cell fits)."""


class PlanningCancelled(Exception):
    """A plan was abandoned because its caller asked it to stop (newer input arrived)."""
