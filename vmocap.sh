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
  # npm installs the npm packages of detect/ and web/ (their package-lock.json); checked as a
  # command, since another Node.js build (NodeSource's) may provide it instead of Debian's packages.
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
  install_npm_packages
}

# The npm packages of a folder (pinned by its package-lock.json) into FOLDER/node_modules, unless
# MARKER is there already. Not fatal: everything else works without them, and the command that needs
# them says what is missing.
#   install_npm FOLDER MARKER WHAT
install_npm() {
  [[ -f $ROOT/$1/node_modules/$2 ]] && return 0
  echo "vmocap.sh: installing $3 into $1/node_modules" >&2
  (cd "$ROOT/$1" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "vmocap.sh: warning: npm ci failed in $1/; $3 will be missing" >&2
}

# vmocap detect's MediaPipe Pose (detect/) and the editor's three.js for its 3D view (web/).
install_npm_packages() {
  install_npm detect @mediapipe/pose/pose.js "vmocap detect's npm package (MediaPipe Pose)"
  install_npm web three/build/three.module.js "the editor's 3D view (three.js)"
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
