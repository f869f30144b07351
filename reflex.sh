#!/usr/bin/env bash
# Reflex's entry points (see README.md):
#   ./reflex.sh suite   install what the main job needs, build it, run the scenario suite (out/)
#   ./reflex.sh test    install what the tests need, build them, run every ctest label
#   ./reflex.sh ci      the CI-only stages that .ci/run adds after the test command: the benchmark
#                       build, the AddressSanitizer + UBSan build and its ctest (build-asan/), and
#                       a fixed-seed fuzz smoke of every parser (build-fuzz/)
# Each is quick when nothing changed: apt-get runs only for missing packages, CMake configures
# again only when the last configure did not succeed or its options or packages changed, and the
# build is incremental (in build/).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
# ccache, when installed, is used as the compiler launcher; the base folder makes its hits
# independent of where the checkout is (paths on the command lines are rewritten relative to it,
# and no absolute path is a macro: cmake/ReflexHelpers.cmake, reflex_path_definitions), and
# CCACHE_NOHASHDIR lets the -g builds (sanitizer, fuzz) hit too: the debug information of an
# object from the cache then names the build folder it was first compiled in (a sanitizer's
# stack trace may show that folder; the file and line within the repository are right).
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}

# Debian 12 packages, per command. The main job needs only the first list; the tests add the test
# frameworks and the independent implementations they check against; the CI stages add Google
# Benchmark and clang (libFuzzer, its sanitizer runtimes and the OpenMP runtime that SUNDIALS's
# CMake config asks for).
SUITE_PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev liburdfdom-dev libyaml-cpp-dev
  libsundials-dev libbullet-dev libosmesa6-dev libpng-dev
  libplplot-dev plplot-driver-cairo fonts-dejavu-core libfreetype-dev libfontconfig-dev
  ffmpeg
)
TEST_PACKAGES=(
  "${SUITE_PACKAGES[@]}"
  libgtest-dev libgmock-dev
  liborocos-kdl-dev libkdl-parser-dev libalglib-dev
  slurm-wlm munge
)
CI_PACKAGES=(
  "${TEST_PACKAGES[@]}"
  libbenchmark-dev
  clang libclang-rt-14-dev libomp-14-dev
)
BUILD_DIR=${REFLEX_BUILD_DIR:-build}
JOBS=$(nproc 2>/dev/null || echo 2)

# ensure_packages PACKAGE...: install the missing ones with apt-get.
ensure_packages() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "reflex: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || {
      echo "error: Debian packages ${missing[*]} are missing. Fix: run as root, or" \
        "apt-get install ${missing[*]}" >&2
      exit 2
    }
    sudo=(sudo)
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
}

# configure DIR PACKAGES_NAME CMAKE_ARG...: run CMake on DIR unless its last configure succeeded
# with the same arguments and the same package set (names and versions). The stamp that says so is
# written only after a successful configure; a configure that failed leaves no stamp, and then the
# cache is removed first, so that nothing it found missing or half-found stays cached.
configure() {
  local dir=$1 packages_name=$2
  shift 2
  local -n packages=$packages_name
  local launcher=()
  command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  local stamp="$dir/reflex-configure.stamp" want
  want=$(printf '%s\n' "CXX=${CXX:-}" "$@" "${launcher[@]}"
    dpkg-query -W -f='${Package} ${Version}\n' "${packages[@]}" 2>/dev/null)
  if [ -f "$dir/CMakeCache.txt" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    return 0
  fi
  [ -f "$stamp" ] || rm -f "$dir/CMakeCache.txt"
  rm -f "$stamp"
  cmake -S . -B "$dir" "$@" "${launcher[@]}"
  printf '%s\n' "$want" >"$stamp"
}

# The options of build/ per command: the main job builds neither tests nor benchmarks.
SUITE_OPTIONS=(-DCMAKE_BUILD_TYPE=Release -DREFLEX_BUILD_TESTS=OFF -DREFLEX_BUILD_BENCHMARKS=OFF)
TEST_OPTIONS=(-DCMAKE_BUILD_TYPE=Release -DREFLEX_BUILD_TESTS=ON -DREFLEX_BUILD_BENCHMARKS=OFF)
CI_OPTIONS=(-DCMAKE_BUILD_TYPE=Release -DREFLEX_BUILD_TESTS=ON -DREFLEX_BUILD_BENCHMARKS=ON)

run_suite() {
  # The scenario suite: every scenario file, all cores, into out/ (summary.md, report.html, one
  # folder per scenario and run); then the kinematics reports of the Baxter, Panda and UR5e models
  # at their named poses.
  "$BUILD_DIR/scenarios/reflex" run scenarios/*.yaml --out out
  "$BUILD_DIR/scenarios/reflex_kinematics_report" --urdf assets/baxter/baxter.urdf \
    --reference assets/baxter/left_arm_manipulability.yaml --poses assets/baxter/poses.yaml \
    --out out/kinematics >/dev/null
  "$BUILD_DIR/scenarios/reflex_kinematics_report" --urdf assets/panda/panda.urdf \
    --reference assets/panda/panda_manipulability.yaml --poses assets/panda/poses.yaml \
    --out out/kinematics_panda >/dev/null
  "$BUILD_DIR/scenarios/reflex_kinematics_report" --urdf assets/ur5e/ur5e.urdf \
    --reference assets/ur5e/ur5e_manipulability.yaml --poses assets/ur5e/poses.yaml \
    --out out/kinematics_ur5e >/dev/null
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
  configure "$ASAN_BUILD_DIR" CI_PACKAGES -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DREFLEX_SANITIZE=ON -DREFLEX_BUILD_BENCHMARKS=OFF
  cmake --build "$ASAN_BUILD_DIR" -j "$JOBS"
  ctest --test-dir "$ASAN_BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1500 \
    -LE "$ASAN_EXCLUDED_LABELS"
}

# A short run of every libFuzzer target of tests/fuzz/ from its seed corpus (new inputs collect in
# $FUZZ_BUILD_DIR/fuzz-corpus/, so later runs start further on). A crash input is left in
# $FUZZ_BUILD_DIR/fuzz-artifacts/: fix the parser and add the input to tests/fuzz/regressions/.
run_fuzz_smoke() {
  export_sanitizer_options
  CC=clang CXX=clang++ configure "$FUZZ_BUILD_DIR" CI_PACKAGES -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DREFLEX_FUZZ=ON -DREFLEX_BUILD_TESTS=OFF \
    -DREFLEX_BUILD_BENCHMARKS=OFF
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

# The tests: every ctest label of the normal build. A run that executes no test is a failure.
run_tests() {
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1500 --no-tests=error
}

case "${1:-}" in
  suite)
    ensure_packages "${SUITE_PACKAGES[@]}"
    configure "$BUILD_DIR" SUITE_PACKAGES "${SUITE_OPTIONS[@]}"
    cmake --build "$BUILD_DIR" -j "$JOBS"
    run_suite
    ;;
  test)
    ensure_packages "${TEST_PACKAGES[@]}"
    configure "$BUILD_DIR" TEST_PACKAGES "${TEST_OPTIONS[@]}"
    cmake --build "$BUILD_DIR" -j "$JOBS"
    run_tests
    ;;
  ci)
    ensure_packages "${CI_PACKAGES[@]}"
    configure "$BUILD_DIR" CI_PACKAGES "${CI_OPTIONS[@]}"
    cmake --build "$BUILD_DIR" -j "$JOBS"
    run_sanitizer_tests
    run_fuzz_smoke
    ;;
  *)
    echo "usage: ./reflex.sh suite|test|ci" >&2
    exit 2
    ;;
esac
