"""A report committed under docs/ was computed by the code as it is now: its header names this code's fingerprint."""

from __future__ import annotations

import re
from pathlib import Path

from tetherviz.study.reproduce import code_fingerprint

DOCS = Path(__file__).resolve().parents[1] / "docs"


def assert_computed_by_this_code(report: str, command: str) -> str:
    """Fail unless docs/`report` names this code's fingerprint and the `command` (without --force) that made it;
    returns its header."""
    header = (DOCS / report).read_text().split("\n## ", 1)[0]
    found = re.search(r"code fingerprint `([0-9a-f]+)`", header)
    assert found, f"docs/{report} names no code fingerprint: regenerate it"
    assert found.group(1) == code_fingerprint(), (
        f"docs/{report} is stale (the code it was computed from has changed): regenerate it with `{command} --force`"
    )
    assert f"`{command}`" in header
    return header
