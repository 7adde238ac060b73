#!/usr/bin/env bash
# Everything CI checks, from a fresh machine: set-up, style, the fast lane, the wheel, the slow lanes.
# CI has two cores: work that mostly waits (the wheel's downloads, the browser) runs beside work that computes;
# a failing lane does not stop the others, and the script exits non-zero if any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)  # Debian's, never a download
pip install -e '.[test]'
ruff format --check .
ruff check .
mypy  # the package's types (settings in pyproject.toml): zero errors
logs=$(mktemp -d)

# The package as a user installs it: a wheel, in a fresh environment outside the checkout.
wheel_check() {
    local wheel_dir
    wheel_dir=$(mktemp -d)
    pip wheel --no-deps -q -w "$wheel_dir" .
    python -m venv "$wheel_dir/venv"
    "$wheel_dir/venv/bin/pip" install -q "$wheel_dir"/tetherviz-*.whl
    (cd "$wheel_dir" && "$wheel_dir/venv/bin/tetherviz" simulate mars-matched --json > simulate.json)
    echo "wheel: tetherviz simulate mars-matched --json ran from a fresh environment"
}
wheel_check > "$logs/wheel.log" 2>&1 &
wheel=$!
# The kernels every lane uses, built once here rather than by each lane at once (a no-op when they are cached).
python -c "from tetherviz.core._ahead_of_time import main; raise SystemExit(main())"

# The browser and the slow lanes start now and run beside the fast lane: CI's two cores are kept busy.
python -m pytest -m "browser" -p no:cacheprovider --durations=15 > "$logs/browser.log" 2>&1 &
browser=$!
# The slow lane in two halves, each about half of it: one alone would run on for minutes after the others, on one core.
# The command line in subprocesses:
python -m pytest -m "cli and not browser" -p no:cacheprovider --durations=15 > "$logs/cli.log" 2>&1 &
cli=$!
# the cluster and the long physics checks:
python -m pytest -m "(slow or distributed) and not cli and not browser" -p no:cacheprovider --durations=15 > "$logs/slow.log" 2>&1 &
slow=$!
python -m pytest -m "not browser and not slow and not distributed and not cli" -q || status=$?  # fast lane
# JIT lane: the physics tests on numba's JIT kernels, the path every command takes until its fast start is built
TETHERVIZ_KERNELS=jit python -m pytest -m "not slow" -q tests/test_dynamics.py tests/test_chain_solver.py tests/test_summary.py \
    tests/test_ahead_of_time.py::test_the_suite_runs_the_kernels_it_was_asked_for \
    tests/test_ahead_of_time.py::test_the_jit_kernels_count_no_references || status=$?
wait "$wheel" || { cat "$logs/wheel.log"; status=1; }
cat "$logs/wheel.log"
wait "$cli" || status=$?
cat "$logs/cli.log"
wait "$slow" || status=$?
cat "$logs/slow.log"
wait "$browser" || status=$?
cat "$logs/browser.log"
exit "${status:-0}"
