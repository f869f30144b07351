#!/usr/bin/env bash
# Reflex's two entry points (see README.md):
#   ./reflex.sh suite   install what is missing, build, run the main job (writes under out/)
#   ./reflex.sh test    install what is missing, build, run the whole test suite with ctest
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
  mkdir -p out
  "$BUILD_DIR/scenarios/reflex_kinematics_report" --urdf assets/baxter/baxter.urdf \
    --reference assets/baxter/left_arm_manipulability.yaml --out out/kinematics
  "$BUILD_DIR/scenarios/reflex_track" --urdf assets/baxter/baxter.urdf \
    --reference assets/baxter/left_arm_manipulability.yaml --out out/track
}

run_tests() {
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1500
}

case "${1:-}" in
  suite) ensure_packages; build; run_suite ;;
  test) ensure_packages; build; run_tests ;;
  *)
    echo "usage: ./reflex.sh suite|test" >&2
    exit 2
    ;;
esac
