#!/usr/bin/env bash
# Reflex's two entry points (see README.md):
#   ./reflex.sh suite   install what is missing, build, run the main job (writes under out/)
#   ./reflex.sh test    install what is missing, build, run the whole test suite with ctest, then
#                       again under AddressSanitizer + UBSan (build-asan/), then a short fuzz run
#                       of every parser (build-fuzz/)
# Both are quick when nothing changed: apt-get runs only for missing packages and the build is
# incremental (in build/).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

# Debian 12 packages the build, the tests and the main job need.
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev liburdfdom-dev libyaml-cpp-dev
  libsundials-dev libbullet-dev libosmesa6-dev libpng-dev
  libgtest-dev libbenchmark-dev
  liborocos-kdl-dev libkdl-parser-dev libalglib-dev
  libplplot-dev plplot-driver-cairo fonts-dejavu-core
  clang libclang-rt-14-dev
)
BUILD_DIR=${REFLEX_BUILD_DIR:-build}
JOBS=$(nproc 2>/dev/null || echo 2)

ensure_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "reflex: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || {
      echo "error: packages ${missing[*]} are missing; run as root or install them with apt-get" >&2
      exit 2
    }
    sudo=(sudo)
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
}

build() {
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

run_suite() {
  # The scenario suite: every scenario file, all cores, into out/ (summary.md, report.html, one
  # folder per scenario and run); then the kinematics report of the Baxter model.
  "$BUILD_DIR/scenarios/reflex" run scenarios/*.yaml --out out
  "$BUILD_DIR/scenarios/reflex_kinematics_report" --urdf assets/baxter/baxter.urdf \
    --reference assets/baxter/left_arm_manipulability.yaml --out out/kinematics >/dev/null
  echo "reflex: open out/report.html in a browser (no server needed)"
}

# The sanitizer build (AddressSanitizer + UBSan, gcc, -O1 with assertions) and the fuzz build
# (libFuzzer, clang); see README.md, "Sanitizers and fuzzing".
ASAN_BUILD_DIR=${REFLEX_ASAN_BUILD_DIR:-build-asan}
FUZZ_BUILD_DIR=${REFLEX_FUZZ_BUILD_DIR:-build-fuzz}
# The smoke run of each fuzz target: a fixed seed and a fixed number of inputs from a fresh work
# corpus, so that it explores the same inputs on every machine (7-32 s per target here) and a
# submission cannot fail on an input nobody has seen; the long exploratory runs are made by hand
# (README, "Sanitizers and fuzzing"). REFLEX_FUZZ_SECONDS bounds the time as a safety net.
FUZZ_RUNS=${REFLEX_FUZZ_RUNS:-20000}
FUZZ_SECONDS=${REFLEX_FUZZ_SECONDS:-300}
# ctest labels not run under the sanitizers (each is explained where tests/CMakeLists.txt sets it).
ASAN_EXCLUDED_LABELS=no_sanitizer

# Sanitizer settings for the sanitizer build, its tests and the fuzz targets. A report fails the
# test (the code is built with -fno-sanitize-recover=all).
export_sanitizer_options() {
  export ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
}

run_sanitizer_tests() {
  export_sanitizer_options
  if [ ! -f "$ASAN_BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$ASAN_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DREFLEX_SANITIZE=ON -DREFLEX_BUILD_BENCHMARKS=OFF
  fi
  cmake --build "$ASAN_BUILD_DIR" -j "$JOBS"
  ctest --test-dir "$ASAN_BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1500 \
    -LE "$ASAN_EXCLUDED_LABELS"
}

# A short run of every libFuzzer target of tests/fuzz/ from its seed corpus (new inputs collect in
# $FUZZ_BUILD_DIR/fuzz-corpus/, so later runs start further on). A crash input is left in
# $FUZZ_BUILD_DIR/fuzz-artifacts/: fix the parser and add the input to tests/fuzz/regressions/.
run_fuzz_smoke() {
  export_sanitizer_options
  if [ ! -f "$FUZZ_BUILD_DIR/CMakeCache.txt" ]; then
    CC=clang CXX=clang++ cmake -S . -B "$FUZZ_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DREFLEX_FUZZ=ON -DREFLEX_BUILD_TESTS=OFF \
      -DREFLEX_BUILD_BENCHMARKS=OFF
  fi
  cmake --build "$FUZZ_BUILD_DIR" -j "$JOBS" --target reflex_fuzzers
  local target
  while read -r target; do
    local work="$FUZZ_BUILD_DIR/fuzz-corpus/$target" artifacts="$FUZZ_BUILD_DIR/fuzz-artifacts"
    rm -rf "$work"
    mkdir -p "$work" "$artifacts"
    local dict=()
    [ -f "tests/fuzz/$target.dict" ] && dict=(-dict="tests/fuzz/$target.dict")
    echo "reflex: fuzzing $target ($FUZZ_RUNS inputs, seed 1)"
    if ! "$FUZZ_BUILD_DIR/tests/fuzz/reflex_fuzz_$target" -seed=1 -runs="$FUZZ_RUNS" \
      -max_total_time="$FUZZ_SECONDS" \
      -rss_limit_mb=2048 -timeout=10 "${dict[@]}" \
      -artifact_prefix="$artifacts/$target-" -print_final_stats=1 \
      "$work" "tests/fuzz/corpus/$target" >"$artifacts/$target.log" 2>&1; then
      tail -n 60 "$artifacts/$target.log" >&2
      echo "error: fuzz target $target failed (log: $artifacts/$target.log; the input is in" \
        "$artifacts/). Fix: fix the parser and add the input to tests/fuzz/regressions/$target/" >&2
      return 1
    fi
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$artifacts/$target.log" || true
  done <"$FUZZ_BUILD_DIR/tests/fuzz/fuzz_targets.txt"
}

# The whole suite: the normal build's ctest, then the sanitizer build's, then the fuzz smoke.
run_tests() {
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1500
  run_sanitizer_tests
  run_fuzz_smoke
}

case "${1:-}" in
  suite) ensure_packages; build; run_suite ;;
  test) ensure_packages; build; run_tests ;;
  *)
    echo "usage: ./reflex.sh suite|test" >&2
    exit 2
    ;;
esac
