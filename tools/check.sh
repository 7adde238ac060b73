#!/usr/bin/env bash
# Everything CI checks, from a fresh machine: set-up, style, then the test lanes, fastest first.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)  # Debian's, never a download
pip install -e '.[test]'
ruff format --check .
ruff check .
python -m pytest -m "not browser and not slow and not distributed" -q  # fast lane: physics and units, under a minute
python -m pytest -m "browser or slow or distributed"                   # browser, cluster and long physics checks
