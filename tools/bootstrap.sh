#!/usr/bin/env bash
# One-step set-up for a fresh Debian 12 machine, used by the README's two commands and by CI.
#   tools/bootstrap.sh demo   install what is missing, build, run the main job on the default content
#   tools/bootstrap.sh test   install what is missing, build, run every test (plus the ASan/UBSan build)
# Idempotent: packages already present are skipped and a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglfw3-dev libglm-dev libtinygltf-dev libstb-dev libimgui-dev libhidapi-dev libserialport-dev libmeshoptimizer-dev libfreetype-dev
  nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev libsqlite3-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth twm xdotool assimp-testmodels
  python3-matplotlib
  nodejs npm
  clang libclang-rt-14-dev
)

# Installed as a package, or (npm) provided by another one: NodeSource's nodejs package ships
# npm itself and conflicts with Debian's npm package, so asking apt for npm there would fail.
package_present() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed" && return 0
  [ "$1" = npm ] && command -v npm >/dev/null 2>&1
}

install_missing_packages() {
  local missing=()
  for package in "${PACKAGES[@]}"; do
    package_present "$package" || missing+=("$package")
  done
  if ((${#missing[@]})); then
    echo "bootstrap: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

configure_and_build() {  # build-dir [cmake options...]
  local dir=$1; shift
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S . -B "$dir" -G Ninja "$@"
  fi
  cmake --build "$dir" -j"$(nproc)"
}

# The main build: optimised, with line tables (-g1) for stack traces and profiles. Full debug
# information would cost a fifth more compile time on these 2-core machines.
MAIN_BUILD=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
            "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG")

# lavapipe, Mesa's CPU Vulkan driver, unless the user pinned another.
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}

case "${1:-}" in
  install)  # only the packages (what demo and test install first)
    install_missing_packages
    ;;
  demo)
    install_missing_packages
    configure_and_build build "${MAIN_BUILD[@]}"
    mkdir -p out
    exec tools/demo.sh build/bin/deixis
    ;;
  test)
    install_missing_packages
    configure_and_build build "${MAIN_BUILD[@]}"
    # The Khronos glTF Validator for the GltfValidator tests (a local npm folder; they skip without it).
    tools/gltf_validate.sh --dir build/tools/gltf-validator --install-only ||
      echo "bootstrap: glTF validator unavailable; the GltfValidator tests will skip"
    export DEIXIS_GLTF_VALIDATOR_DIR=$PWD/build/tools/gltf-validator
    (cd build && ctest --output-on-failure -j"$(nproc)" --timeout 600)
    # Sanitizer build of the same tests. Leak checking stays off: the Vulkan loader and
    # Mesa keep process-lifetime allocations that LeakSanitizer would report.
    # -O0: with both sanitizers GCC compiles a file 2.5 times faster than at -O1 (17 s against
    # 44 s for the slowest test file), and the sanitized tests still run in about 2 minutes.
    configure_and_build build-asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O0 -g1" -DDEIXIS_SANITIZE=ON -DDEIXIS_BUILD_BENCHMARKS=OFF
    (cd build-asan && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
       ctest --output-on-failure -j"$(nproc)" --timeout 900)
    # Every libFuzzer target a few seconds over its seed corpus (clang; long runs: docs/CONTRIBUTING.md).
    tools/fuzz.sh --seconds 3 --build build-fuzz
    ;;
  *)
    echo "usage: tools/bootstrap.sh demo|test|install" >&2
    exit 2
    ;;
esac
