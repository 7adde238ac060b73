"""`tetherviz robust-report`: docs/robust-design.md, the four published cases designed to survive dispersions.

`robust_report()` (`_compute`) flies, on one study engine: each published optimum's Monte Carlo and Sobol'
sensitivity, then each model's robust designs (`robust`, once per `Variant`: unguided, and guided with
`guidance = "jettison"`, its options passed through). `_verdicts` judges each statement by a stated criterion applied to the run's
numbers; `report_markdown()` and `write_robust_figures()` (`_report`) only format.
"""

from ._compute import (
    DEFAULT_RODS,
    GUIDED,
    ODDS_PART,
    RIGID,
    UNGUIDED,
    VARIANTS,
    CaseRobustness,
    RobustReport,
    RobustReportSize,
    Variant,
    model_label,
    model_part,
    robust_report,
)
from ._report import figure_names, report_markdown, write_robust_figures
from ._verdicts import (
    guidance_saves_verdict,
    guidance_saving,
    lighter_than_propellant_verdict,
    odds_verdict,
    reaches_verdict,
)

__all__ = [
    "DEFAULT_RODS",
    "GUIDED",
    "ODDS_PART",
    "RIGID",
    "UNGUIDED",
    "VARIANTS",
    "CaseRobustness",
    "RobustReport",
    "RobustReportSize",
    "Variant",
    "figure_names",
    "guidance_saves_verdict",
    "guidance_saving",
    "lighter_than_propellant_verdict",
    "model_label",
    "model_part",
    "odds_verdict",
    "reaches_verdict",
    "report_markdown",
    "robust_report",
    "write_robust_figures",
]
