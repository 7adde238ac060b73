"""Write the teaching presets from the published ones: `python tools/make_teaching_presets.py`.

Each is a published rigid optimum, flown as is or with the flexible model, with a
description that says what to watch in the explorer.
"""

from tetherviz.core.presets import PRESET_DIR, load_preset, save_preset

FLEXIBLE = {"spring": "unstretched"}

TEACHING = {
    "teach-jupiter-bending": (
        "jupiter-unmatched",
        {"rods": 10, **FLEXIBLE},
        (
            "Bending at Jupiter: the published rigid optimum (unmatched, 500 m^2 probe) flown by a 10-rod flexible "
            "tether, spring starting unstretched. Set 'Bending x' to 10 in the follow view and watch the tether bow "
            "as the probe drags through the atmosphere near closest approach; the tension plot climbs well above the "
            "rigid design's breaking load and e_f misses the target. Compare with jupiter-unmatched (rigid)."
        ),
    ),
    "teach-inclined-vs-dumbbell-mars": (
        "mars-matched",
        {},
        (
            "Inclined maneuver (pair with teach-inclined-vs-dumbbell-jupiter): the Mars rigid optimum. Watch the "
            "tether lean about 49 deg from the local vertical at closest approach, the probe trailing; tension "
            "peaks during the pass."
        ),
    ),
    "teach-inclined-vs-dumbbell-jupiter": (
        "jupiter-matched",
        {},
        (
            "Vertical dumbbell (pair with teach-inclined-vs-dumbbell-mars): the Jupiter rigid optimum. Watch the "
            "tether pass through the vertical at closest approach (alpha_min near 0 in the rod-angle plot), hanging "
            "straight down into the atmosphere."
        ),
    ),
    "teach-matched-vs-unmatched-matched": (
        "mars-matched",
        {"rods": 3, **FLEXIBLE},
        (
            "Matched probe (pair with teach-matched-vs-unmatched-unmatched): 560 m^2, probe and tether with equal "
            "ballistic coefficients, flown with 3 rods. Watch the rod-angle plot: the three rods stay together, no "
            "bending; e_f shifts just past 1 (escape), press 'Trim alpha0' to re-trim for the flexible tether."
        ),
    ),
    "teach-matched-vs-unmatched-unmatched": (
        "mars-unmatched",
        {"rods": 3, **FLEXIBLE},
        (
            "Unmatched probe (pair with teach-matched-vs-unmatched-matched): 100 m^2, flown with 3 rods. Watch the "
            "rod angles spread apart during the flythrough (set 'Bending x' to 30 to see it in the scene) and come "
            "back together afterwards; e_f shifts just past 1 (escape), as for the matched probe."
        ),
    ),
    "teach-rigid-vs-flexible-rigid": (
        "jupiter-matched",
        {},
        (
            "Rigid model (pair with teach-rigid-vs-flexible-flexible): the Jupiter matched optimum as designed. "
            "Note F_max against the breaking load and the small normal forces at both ends."
        ),
    ),
    "teach-rigid-vs-flexible-flexible": (
        "jupiter-matched",
        {"rods": 3, **FLEXIBLE},
        (
            "Flexible model (pair with teach-rigid-vs-flexible-rigid): the same Jupiter maneuver with 3 rods. Watch "
            "the tension rise well above the rigid value, the larger normal force at the orbiter than at the probe, "
            "and the small oscillations left in the rod angles after the pass."
        ),
    ),
}


def main():
    for name, (base, changes, description) in TEACHING.items():
        title = "Teaching: " + name.removeprefix("teach-").replace("-", " ")
        maneuver = load_preset(base).replace(**changes, description=description, name=title)
        print(save_preset(maneuver, PRESET_DIR / f"{name}.toml"))


if __name__ == "__main__":
    main()
