#!/usr/bin/env bash
# Installs the Debian packages glcave needs (only those missing; quiet when all are there),
# then configures and builds. Build trees:
#   build/        RelWithDebInfo, gcc: everything
#   build-asan/   ASan + UBSan, gcc: the non-GL libraries and their tests
#   build-fuzz/   clang + libFuzzer + ASan/UBSan: the fuzz targets
# Usage: scripts/setup.sh [--no-asan] [--no-fuzz]
set -euo pipefail
cd "$(dirname "$0")/.."

want_asan=1
want_fuzz=1
for a in "$@"; do
  case "$a" in
    --no-asan) want_asan=0 ;;
    --no-fuzz) want_fuzz=0 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$a' (try --help)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config python3
  libgtest-dev libgmock-dev
  zlib1g-dev liblz4-dev libzstd-dev libsodium-dev liblzo2-dev
  libnorm-dev nlohmann-json3-dev
  clang-14 libclang-rt-14-dev clang-format-14
  llvm-14  # llvm-symbolizer-14: names the shim's frames in tests/e2e/shim_lsan.sh's leak report
  iproute2 nftables
  libglm-dev libstb-dev duktape-dev libtinyobjloader-dev libtinygltf-dev libhidapi-dev
  # GL: headless Mesa (llvmpipe) through EGL and OSMesa, the registry, GL programs, X for GLX
  khronos-api libegl-dev libgl-dev libgles-dev libosmesa6-dev libgl1-mesa-dri libegl-mesa0
  mesa-utils glmark2-x11 glmark2-es2-x11 xvfb xauth libglfw3-dev apitrace
  libxrandr-dev  # GLFW's glfw3native.h (slave/display_glfw.cpp) includes Xrandr.h
  # avatar (Cal3D), the VLF reference tracer, the console's browser test
  libcal3d12-dev libembree-dev chromium chromium-driver python3-selenium
  # rigid bodies of the library scene (issue 8)
  libbullet-dev
  # skinned meshes through assimp, and its test models' real human (avatar/assimp_character)
  libassimp-dev assimp-testmodels
  # real X key and mouse events for the host's window test (scripts/tests/xtest_send.py)
  libxtst6
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

jobs=$(nproc)

configure() {  # dir, extra cmake args...
  local dir=$1
  shift
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S . -B "$dir" -G Ninja "$@" >/dev/null
  fi
}

configure build -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$jobs" -- -k 0 | grep -vE '^\[|^ninja: no work to do' || true
cmake --build build -j "$jobs" >/dev/null  # fails loudly if the first pass failed

if ((want_asan)); then
  configure build-asan -DCMAKE_BUILD_TYPE=Debug -DGLCAVE_SANITIZE=ON
  cmake --build build-asan -j "$jobs" >/dev/null
fi

if ((want_fuzz)); then
  configure build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGLCAVE_FUZZ=ON \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
  cmake --build build-fuzz -j "$jobs" --target fuzzers >/dev/null  # the fuzzers only
fi
