"""The errors tetherviz raises: one base class, so a caller can catch them all at once."""

from __future__ import annotations

import difflib
import reprlib


class TetherVizError(Exception):
    """Base of every error the library raises on purpose (bad input, a run that cannot go on)."""


class ParameterError(TetherVizError, ValueError):
    """A parameter is out of range or malformed; the message names the field. `detail` is the message
    without the field; `allowed` and `unit` are the field's range and unit when it has them."""

    def __init__(self, field_name: str, message: str, allowed: str | None = None, unit: str | None = None):
        self.field, self.detail, self.allowed, self.unit = field_name, message, allowed, unit
        super().__init__(f"{field_name}: {message}")

    def where(self, place: str) -> ParameterError:
        """The same error, its message saying where the value came from (a file)."""
        return ParameterError(self.field, f"{self.detail} ({place})", allowed=self.allowed, unit=self.unit)


class NotFinishedError(TetherVizError):
    """The input was fine but the work could not be finished: a flight the integrator or its budget
    stopped, a study whose cluster was lost (what was gathered is kept, marked incomplete)."""


class SimulationError(NotFinishedError, RuntimeError):
    """The integrator could not continue (step-size collapse, non-finite state)."""


class SimulationBudgetError(SimulationError):
    """A run took more wall time or steps than its budget; the message says what made it slow."""


class SimulationCancelled(TetherVizError, RuntimeError):
    """A newer request or the user stopped the run."""


class OutputError(TetherVizError, OSError):
    """A result could not be written where asked (missing folder, existing file without --force)."""


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = 3, 60, 60, 40
LONGEST_NAME = 100  # characters; a longer key cannot be a field's name, and is shortened in a message
LONGEST_INT_SHOWN_BITS = 1000  # about 300 digits; repr of an int past 4300 digits raises in Python 3.11


def shown(value) -> str:
    """A value as an error message quotes it: short and on one line, however long or deep it is."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > LONGEST_INT_SHOWN_BITS:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    return _SHORT.repr(value).replace("\n", "\\n")


def did_you_mean(word: str, choices, spelled: dict[str, str] | None = None) -> str:
    """' (did you mean 'x'?)' for the closest of `choices` to `word` (as `spelled` maps it, when
    the choices are folded), or '' when none is close."""
    near = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6) if len(word) <= LONGEST_NAME else []
    return f" (did you mean {(spelled or {}).get(near[0], near[0])!r}?)" if near else ""
