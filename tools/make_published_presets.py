"""Write the four published presets from the published rigid optima: `python tools/make_published_presets.py`.

The rows come from `tetherviz.study.published`; alpha0 (not published) is found by trim.
"""

from tetherviz.core.params import Maneuver
from tetherviz.core.presets import save_preset
from tetherviz.design.trim import trim_alpha0
from tetherviz.study.published import CASE_LABELS, CASES, PUBLISHED_RIGID


def _description(case: str) -> str:
    p = PUBLISHED_RIGID[case]
    area = f"{p.probe_area_m2:g} m^2"
    alpha = f"{round(p.alpha_min_deg)} deg"
    return {
        "mars-matched": f"Published rigid-model optimum at Mars with a probe of {area}, so large that probe and tether "
        "have equal ballistic coefficients. An inclined maneuver: the tether leans about "
        f"{alpha} from the vertical at closest approach. alpha0 found by trim.",
        "mars-unmatched": f"Published rigid-model optimum at Mars with a {area} probe (unmatched ballistic "
        f"coefficients). Inclined maneuver, alpha_min about {alpha}. alpha0 found by trim.",
        "jupiter-matched": f"Published rigid-model optimum at Jupiter with a {area} probe (matched ballistic "
        "coefficients). A vertical-dumbbell maneuver: the tether hangs almost straight down at "
        "closest approach. alpha0 found by trim.",
        "jupiter-unmatched": f"Published rigid-model optimum at Jupiter with a {area} probe. Vertical dumbbell, "
        f"alpha_min about {alpha}. alpha0 found by trim.",
    }[case]


def published_maneuvers() -> dict[str, Maneuver]:
    """The published rows as maneuvers, alpha0 not yet trimmed."""
    return {
        case: Maneuver(
            name=f"{CASE_LABELS[case]} (published rigid optimum)",
            description=_description(case),
            **PUBLISHED_RIGID[case].maneuver_fields(),
        )
        for case in CASES
    }


def main() -> None:
    for key, m in published_maneuvers().items():
        tr = trim_alpha0(m)
        save_preset(tr.maneuver.replace(alpha0_deg=round(tr.alpha0_deg, 6)), f"presets/{key}.toml")
        print(key, tr.alpha0_deg)


if __name__ == "__main__":
    main()
