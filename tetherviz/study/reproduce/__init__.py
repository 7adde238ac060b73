"""`tetherviz reproduce`: the published study rerun end to end, and its Markdown report.

`reproduce()` computes everything into a `Reproduction` (`_compute`): the published rigid optima flown
as given; rigid optimisations started away from them; the flexible study (3 rods; spring start;
N = 3, 10, 20); flexible optimisations (3 and 10 rods); corridors and design maps. `_numbers` reads
plain numbers and every fact the report states from it; `_verdicts` judges every statement by a stated
criterion applied to that run's numbers (`Verdict`), saying "reproduced" only where the criterion holds;
`report_markdown()` (`_report`) formats it all without flying anything, published values
(`tetherviz.study.published`) beside reproduced ones. Nothing here tunes the model.
"""

from .._measures import PASS_FRACTION, bending, peak_tension_after_closest_approach_s
from ._compute import (
    CORRIDOR_DESIGNS,
    DESIGN_MAP_POINTS,
    DESIGN_MAP_SPAN,
    FINGERPRINTED,
    FLEXIBLE_VARIANTS,
    PARTS,
    Reproduction,
    away_from_optimum,
    code_fingerprint,
    design_map_figure_name,
    design_map_figure_paths,
    flight_row,
    reproduce,
    write_design_map_figures,
)
from ._numbers import (
    FlexibleStudy,
    by_rods,
    corridor_numbers,
    design_map_numbers,
    falls_with_rods,
    flexible_optimum_numbers,
    flexible_study_facts,
    flexible_study_numbers,
    grows_with_rods,
    largest_rods_gap,
    lighter_than_published,
    mars_unresolved,
    rigid_flight_numbers,
    rigid_optimum_numbers,
    rigid_spin_change,
    sign_follows_spring,
    slack_at_closest_approach,
    start_spread_pct,
)
from ._report import report_markdown, verdict_table
from ._verdicts import (
    Verdict,
    design_map_verdicts,
    flexible_flight_verdicts,
    flexible_optimum_verdicts,
    rigid_flight_verdicts,
    rigid_optimum_verdicts,
)

__all__ = [
    "CORRIDOR_DESIGNS",
    "DESIGN_MAP_POINTS",
    "DESIGN_MAP_SPAN",
    "FINGERPRINTED",
    "FLEXIBLE_VARIANTS",
    "PARTS",
    "PASS_FRACTION",
    "FlexibleStudy",
    "Reproduction",
    "Verdict",
    "away_from_optimum",
    "bending",
    "by_rods",
    "code_fingerprint",
    "corridor_numbers",
    "design_map_figure_name",
    "design_map_figure_paths",
    "design_map_numbers",
    "design_map_verdicts",
    "falls_with_rods",
    "flexible_flight_verdicts",
    "flexible_optimum_numbers",
    "flexible_optimum_verdicts",
    "flexible_study_facts",
    "flexible_study_numbers",
    "flight_row",
    "grows_with_rods",
    "largest_rods_gap",
    "lighter_than_published",
    "mars_unresolved",
    "peak_tension_after_closest_approach_s",
    "report_markdown",
    "reproduce",
    "rigid_flight_numbers",
    "rigid_flight_verdicts",
    "rigid_optimum_numbers",
    "rigid_optimum_verdicts",
    "rigid_spin_change",
    "sign_follows_spring",
    "slack_at_closest_approach",
    "start_spread_pct",
    "verdict_table",
    "write_design_map_figures",
]
