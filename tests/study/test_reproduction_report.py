"""The committed reproduction report (docs/reproduction.md) was computed by the code as it is now."""

from __future__ import annotations

import re
from pathlib import Path

from tetherviz.study.reproduce import code_fingerprint

REPORT = Path(__file__).resolve().parents[2] / "docs" / "reproduction.md"


def test_the_committed_report_comes_from_this_code():
    header = REPORT.read_text().split("\n## ", 1)[0]
    found = re.search(r"code fingerprint `([0-9a-f]+)`", header)
    assert found, "docs/reproduction.md names no code fingerprint: regenerate it"
    assert found.group(1) == code_fingerprint(), (
        "docs/reproduction.md is stale (the code it was computed from has changed): "
        "regenerate it with `tetherviz reproduce -o docs/reproduction.md --force`"
    )
    assert "`tetherviz reproduce -o docs/reproduction.md`" in header
