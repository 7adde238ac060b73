"""The browser explorer: a viser app over the simulation core.

The explorer only reads `ManeuverResult`s; it never computes physics of its own.
viser is imported on first use, so the rest of the command line stays quick to start.
"""

DEFAULT_PRESET = "mars-unmatched"  # a published optimum that captures: the first screen shows success
DEFAULT_LESSON = "bending"  # tetherviz/lessons/bending.toml: what `serve --lesson` opens
RUN_BUDGET_S = 15.0  # wall seconds one simulation may take: no tab holds a core for long

__all__ = ["DEFAULT_LESSON", "DEFAULT_PRESET", "RUN_BUDGET_S", "Explorer", "serve"]


def __getattr__(name):
    if name in ("Explorer", "serve"):
        from . import _app

        return getattr(_app, name)
    raise AttributeError(name)


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})  # the names loaded on first use too
