#!/usr/bin/env bash
# One entry point for a new user on Debian 12:
#   ./vmocap.sh demo   install what is missing, build, run the main job on the embedded default clip
#   ./vmocap.sh test   install what is missing, build, run the whole test suite
#   ./vmocap.sh build  install and build only
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$(pwd)
BUILD=${VMOCAP_BUILD_DIR:-$ROOT/build}

PACKAGES=(build-essential cmake ninja-build pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev libcpp-httplib-dev libceres-dev libtinygltf-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libgtest-dev libgmock-dev libbenchmark-dev ffmpeg chromium)

install_dependencies() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  # npm installs the detector's npm package (detect/package-lock.json); checked as a command, since
  # another Node.js build (NodeSource's) may provide it instead of Debian's packages.
  command -v npm >/dev/null || missing+=(nodejs npm)
  ((${#missing[@]} == 0)) && return 0
  echo "vmocap.sh: installing ${missing[*]}" >&2
  local sudo=""
  [[ $(id -u) -ne 0 ]] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

build() {
  install_dependencies
  # VMOCAP_CMAKE_ARGS: extra configure options (CI sets -DVMOCAP_WERROR=ON).
  # shellcheck disable=SC2086
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release ${VMOCAP_CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD" -j"$(nproc)"
  install_detector
}

# vmocap detect's npm package (MediaPipe Pose, pinned by detect/package-lock.json) into
# detect/node_modules. Not fatal: everything else works without it, and vmocap detect says what is
# missing.
install_detector() {
  [[ -f $ROOT/detect/node_modules/@mediapipe/pose/pose.js ]] && return 0
  echo "vmocap.sh: installing the detector's npm package into detect/node_modules" >&2
  (cd "$ROOT/detect" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "vmocap.sh: warning: npm ci failed in detect/; vmocap detect will not run" >&2
}

case "${1:-}" in
  build) build ;;
  demo)
    build
    OUT=${2:-$ROOT/out/demo}
    mkdir -p "$OUT"
    "$BUILD/apps/vmocap/vmocap" demo --out "$OUT"
    ;;
  test)
    build
    cd "$BUILD" && ctest --output-on-failure -j"$(nproc)"
    ;;
  *)
    echo "usage: ./vmocap.sh demo [OUT_DIR] | test | build" >&2
    exit 2
    ;;
esac
