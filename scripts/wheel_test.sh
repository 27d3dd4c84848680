#!/usr/bin/env bash
# The Python wheel as a user gets it: `pip wheel ./python` (which builds the library with cargo and puts it
# in the wheel), installed into a fresh venv, then imported and used from a directory outside the clone,
# without REACTIVE_GRASP_LIBRARY (python/tests/installed_wheel_check.py). Called by scripts/physics_test.sh.
# Environment: RG_WHEEL_TEST_DIR (default build/wheel-test) for the wheel and the venv.
set -euo pipefail
cd "$(dirname "$0")/.."
work="${RG_WHEEL_TEST_DIR:-build/wheel-test}"
# Debian's interpreter, not a pyenv shim that may come first on PATH.
python=/usr/bin/python3
[ -x "$python" ] || python="$(command -v python3)"
rm -rf "$work"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
"$python" -m venv "$work/venv"
echo "== wheel: pip wheel ./python"
"$work/venv/bin/python" -m pip wheel -q --no-deps -w "$work/dist" ./python
wheels=("$work"/dist/reactive_grasp-*.whl)
echo "built ${wheels[*]##*/}"
"$work/venv/bin/python" -m pip install -q "${wheels[@]}"
outside="$(mktemp -d)"
trap 'rm -rf "$outside"' EXIT
cp python/tests/installed_wheel_check.py "$outside/"
(cd "$outside" && env -u REACTIVE_GRASP_LIBRARY "$work/venv/bin/python" installed_wheel_check.py "${wheels[0]}")
