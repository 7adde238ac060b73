"""`tetherviz beyond`: the four published optima flown beyond the paper's model, and its Markdown report.

`beyond()` (`_compute`) flies every published optimum as published, in an atmosphere turning with the
planet both ways, on tabulated profiles (the exponential written as a table, and that table with a density
perturbation correlated in altitude) and with heating on for every material; it reads plain numbers from
each flight and judges feasibility by one stated criterion (`FEASIBLE`). `report_markdown()` and
`write_figures()` (`_report`) only format them.
"""

from ._compute import (
    FEASIBLE,
    HEATED,
    PERTURBATION,
    VARIANTS,
    Beyond,
    Flight,
    below_service_limit,
    beyond,
    feasibility,
    survivors,
)
from ._report import FIGURE_NAME, figure_path, report_markdown, write_figures

__all__ = [
    "FEASIBLE",
    "FIGURE_NAME",
    "HEATED",
    "PERTURBATION",
    "VARIANTS",
    "Beyond",
    "Flight",
    "below_service_limit",
    "beyond",
    "feasibility",
    "figure_path",
    "report_markdown",
    "survivors",
    "write_figures",
]
