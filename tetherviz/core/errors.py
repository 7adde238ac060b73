"""The errors tetherviz raises: one base class, so a caller can catch them all at once."""

from __future__ import annotations


class TetherVizError(Exception):
    """Base of every error the library raises on purpose (bad input, a run that cannot go on)."""


class ParameterError(TetherVizError, ValueError):
    """A parameter is out of range or malformed; the message names the field."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


class SimulationError(TetherVizError, RuntimeError):
    """The integrator could not continue (step-size collapse, non-finite state)."""


class SimulationBudgetError(SimulationError):
    """A run took more wall time or steps than its budget; the message says what made it slow."""


class SimulationCancelled(TetherVizError, RuntimeError):
    """A newer request or the user stopped the run."""


class OutputError(TetherVizError, OSError):
    """A result could not be written where asked (missing folder, existing file without --force)."""
