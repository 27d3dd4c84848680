#!/usr/bin/env bash
# The Python binding's and the physics harness's tests, the installed wheel (scripts/wheel_test.sh), then a short fixed-seed subset of the physics suite
# (python -m physics.bench ci: 9 trials, 3 per law, seconds). Creates build/physics-venv itself (scripts/physics_env.sh)
# and builds the library if needed. Called at the end of scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -p reactive_grasp_c
export REACTIVE_GRASP_LIBRARY="$PWD/target/release/libreactive_grasp.so"
python="$(bash scripts/physics_env.sh)"
echo "== pytest python/tests physics/tests"
"$python" -m pytest -q python/tests physics/tests
# The wheel a user installs: it carries the library and works from outside the clone.
bash scripts/wheel_test.sh
echo "== physics CI subset: python -m physics.bench ci"
rm -rf build/physics-ci
"$python" -m physics.bench ci --seed 1 --out build/physics-ci >/dev/null
# The subset's invariant (the harness's outcomes are results, not asserted): no stream limit violation.
"$python" - <<'PY'
import csv, sys
from physics import bench
rows = list(csv.DictReader(open("build/physics-ci/ci_trials.csv")))
expected = len(bench.plan("ci", 1, 1))  # every cell once per method
bad = [r for r in rows if int(r["limit_violations"]) != 0]
print(f"physics CI subset: {len(rows)} trials, {sum(r['success'] == 'True' for r in rows)} lifted, "
      f"{len(bad)} with stream limit violations")
sys.exit(1 if bad or len(rows) != expected else 0)
PY
