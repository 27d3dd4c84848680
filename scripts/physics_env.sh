#!/usr/bin/env bash
# Creates (or reuses) build/physics-venv: Debian's python3 with the pinned physics/requirements.txt and the
# reactive_grasp Python binding (pip install ./python). Prints the venv's python on stdout.
# Needs python3-venv (.ci/run installs it). Environment: RG_PHYSICS_VENV (default build/physics-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${RG_PHYSICS_VENV:-build/physics-venv}"
# Debian's interpreter, not a pyenv shim that may come first on PATH.
python=/usr/bin/python3
[ -x "$python" ] || python="$(command -v python3)"
stamp="$venv/.requirements.sha256"
want="$(cat physics/requirements.txt python/pyproject.toml python/reactive_grasp/*.py | sha256sum | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "== physics venv: $venv" >&2
  rm -rf "$venv"
  "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install -q -r physics/requirements.txt >&2
  "$venv/bin/python" -m pip install -q --no-deps ./python >&2
  echo "$want" >"$stamp"
fi
echo "$PWD/$venv/bin/python"
