"""`tetherviz presets` and `tetherviz fields`: what there is to fly, and every field a preset may set."""

from __future__ import annotations

from ..core.params import REQUIRED_FIELDS, field_rows
from ..core.presets import PRESET_DIR, load_preset, preset_names
from ._common import print_json


def _first_sentence(text: str) -> str:
    head = text.split(". ")[0].strip()
    return head if head.endswith(".") else head + "."


def cmd_presets(args):
    rows = []
    for name in preset_names():
        m = load_preset(name)
        rows.append(
            {"preset": name, "planet": m.planet, "model": m.model, "rods": m.rods, "description": m.description}
        )
    if args.json:
        print_json({"folder": str(PRESET_DIR), "presets": rows})
        return
    width = max(len(r["preset"]) for r in rows)
    print(f"presets in {PRESET_DIR} (give a name, in any case, or the path of your own file):")
    for r in rows:
        print(f"  {r['preset'].ljust(width)}  {r['planet']}, {r['model']}: {_first_sentence(r['description'])}")


def cmd_fields(args):
    rows = field_rows()
    if args.json:
        print_json({"required": list(REQUIRED_FIELDS), "fields": rows})
        return
    w = {k: max(len(k), *(len(r[k]) for r in rows)) for k in ("name", "unit", "default")}
    print(f"{'field'.ljust(w['name'])}  {'unit'.ljust(w['unit'])}  {'default'.ljust(w['default'])}  allowed")
    for r in rows:
        print(
            f"{r['name'].ljust(w['name'])}  {r['unit'].ljust(w['unit'])}  {r['default'].ljust(w['default'])}  {r['allowed']}"
        )
    print('\n"required": a preset file names the field, or says `extends = "PRESET"` and gives only the differences.')


def register(sub) -> None:
    p = sub.add_parser("presets", help="list the presets with their one-line descriptions")
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    p.set_defaults(func=cmd_presets)

    p = sub.add_parser("fields", help="list every preset field with its unit, default and allowed range")
    p.add_argument("--json", action="store_true", help="print the fields as JSON")
    p.set_defaults(func=cmd_fields)
