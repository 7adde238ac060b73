"""Write the teaching presets from the published ones: `python tools/make_teaching_presets.py`.

What each preset is and what it shows are declared once, in `tetherviz.study.teaching`: this tool
makes each maneuver (`make`) and writes its description from its claims;
`tests/test_teaching_presets.py` flies the written presets and checks the same claims.
"""

from tetherviz.core.maneuver import simulate
from tetherviz.core.presets import PRESET_DIR, load_preset, save_preset
from tetherviz.study.teaching import TEACHING, make


def main():
    for preset in TEACHING:
        path = save_preset(make(preset), PRESET_DIR / f"{preset.name}.toml")
        checked = preset.check(simulate(load_preset(path)))
        failing = [words for words, (_, holds) in checked.items() if not holds]
        print(path, f"claims that do not hold: {failing}" if failing else "every claim holds")


if __name__ == "__main__":
    main()
