#!/usr/bin/env bash
# The project's test command (README.md, "Test it"); .ci/run runs exactly this. It first installs
# the Debian packages it needs (scripts/install_deps.sh). Rust: fmt, clippy, cargo test. Then the
# committed C header must equal the generated one (tools/rg-header --check), and the C/C++ side
# (CMake) is configured, built
# and tested twice: build/ (Release) and build-sanitize/ (-DRG_SANITIZE=ON: ASan + UBSan on the
# C/C++ code; the Rust library is not instrumented).
#
# Environment: RG_JOBS (default 2) parallel jobs for cmake --build and ctest; RG_ROS_CONTROL_SRC
# (optional) the ros_control release sources (.ci/run passes CI's vendored copy).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RG_JOBS:-2}"
SECONDS=0
stage() { printf '== %s (at %ds)\n' "$1" "$SECONDS"; }

stage "Debian packages (scripts/install_deps.sh)"
bash scripts/install_deps.sh
if [ -n "${RG_ROS_CONTROL_SRC:-}" ] && [ -d "$RG_ROS_CONTROL_SRC" ]; then
  echo "ros_control sources: $RG_ROS_CONTROL_SRC"
else
  echo "RG_ROS_CONTROL_SRC not set: nothing that needs the ros_control sources will run (the ROS tests build against the package's stand-ins)"
fi

stage "formatting"
cargo fmt --all -- --check
bash scripts/check_format.sh
stage "clippy (warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings
stage "Rust tests: cargo test --workspace"
cargo test --workspace --locked
stage "Rust API docs: cargo doc (warnings are errors)"
RUSTDOCFLAGS=-Dwarnings cargo doc --workspace --no-deps --locked

# The paper's experiments (docs/RESULTS.md): the whole suite in release mode. Its invariants
# (zero limit violations, clearance >= d_min; rankings are results, never asserted) are
# asserted by sim/tests/bench.rs above; here the committed tables are regenerated and compared.
# A difference is reported, not fatal: the trials are deterministic on one machine, but libm
# may round differently on another CPU. Regenerate with the commands in docs/RESULTS.md.
stage "evaluation suite: rgc bench all, compared with docs/results"
cargo build --release --locked -p rgc
rm -rf build/rgc-bench
mkdir -p build
target/release/rgc bench all --seed 1 --out build/rgc-bench >/dev/null
target/release/rgc bench all --seed 1 --paper-law --out build/rgc-bench/paper-law >/dev/null
stale=0
for f in docs/results/*.md docs/results/paper-law/*.md; do
  if ! diff -u "$f" "build/rgc-bench/${f#docs/results/}"; then stale=1; fi
done
if [ "$stale" = 1 ]; then
  echo "WARNING: docs/results differs from what rgc bench produces now (diff above)" >&2
else
  echo "docs/results reproduced exactly"
fi

# The committed C header and the Python binding's generated ctypes module must be the ones generated from
# rust-core/src and rust-ffi/src (tools/rg-header runs cbindgen and writes what macros generate); the build
# never writes them.
stage "generated include/reactive_grasp.h and python/reactive_grasp/_abi_generated.py are current (rg-header --check)"
if ! cargo run --locked -q -p rg-header -- --check; then
  echo "a generated file is stale: run \`cargo run -p rg-header -- --write\` and commit it" >&2
  exit 1
fi

stage "C/C++: configure, build and ctest in build/"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DRG_BUILD_BENCHMARKS=ON
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

# The benchmark first checks that reactive_grasp and KDL agree (exit 1 otherwise); a very
# short run here proves that and that it runs. Its timings are read in docs/PERFORMANCE.md,
# never asserted.
stage "benchmark smoke run (FK vs KDL agreement)"
build/bench/rg_bench_fk --benchmark_min_time=0.01 >/dev/null

# Same cargo output as build/ and the cargo steps above (target/; Rust is not instrumented), so
# cargo builds nothing again.
stage "C/C++ with AddressSanitizer + UBSan: configure, build and ctest in build-sanitize/"
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DRG_SANITIZE=ON
cmake --build build-sanitize -j"$jobs"
ctest --test-dir build-sanitize --output-on-failure -j"$jobs"

if [ -f scripts/ros_test.sh ] && [ -d ros1_wrapper ]; then
  stage "ROS 1 wrapper: catkin build, gtest and rostest (scripts/ros_test.sh)"
  bash scripts/ros_test.sh
fi

stage "Python binding and MuJoCo physics harness: pytest and the CI subset (scripts/physics_test.sh)"
bash scripts/physics_test.sh

stage "all tests passed"
