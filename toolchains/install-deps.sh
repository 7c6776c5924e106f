#!/usr/bin/env bash
# Installs the Debian 12 packages attslam needs, skipping those already present.
#
#   toolchains/install-deps.sh            build + tests + benchmarks
#   toolchains/install-deps.sh --cross    also the aarch64 cross toolchain and qemu-user (ARM boards)
#   toolchains/install-deps.sh --bench    also Ceres (bench-only reference for the BA solver)
#   toolchains/install-deps.sh --torch    also PyTorch for quantized_models/tools (export, golden data, training)
#   toolchains/install-deps.sh --dev      also clang-format, clang-tidy
#   toolchains/install-deps.sh --fuzz     also clang and its sanitizer runtimes (libFuzzer), for the fuzz preset
#   toolchains/install-deps.sh --shared-tools  also numpy and OpenCV for Debian's python3, which
#                                         ../shared/tools/render_euroc_like.py needs (tests rendering with it)
#   toolchains/install-deps.sh --browser  also Chromium, which the `browser` tests open `attslam report`'s page in
#
# Runs apt-get as root, or through sudo when not root. Nothing is downloaded from anywhere but Debian's mirrors.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev
  libopencv-dev libopencv-contrib-dev
  libsuitesparse-dev
  libtbb-dev
  nlohmann-json3-dev
  libyaml-cpp-dev
  libcli11-dev
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
)
for arg in "$@"; do
  case "$arg" in
    --cross) packages+=(crossbuild-essential-arm64 qemu-user) ;;
    --bench) packages+=(libceres-dev) ;;
    --torch) packages+=(python3-torch python3-numpy python3-pil) ;;
    --dev) packages+=(clang-format clang-tidy) ;;
    --fuzz) packages+=(clang libclang-rt-14-dev) ;;
    --shared-tools) packages+=(python3-numpy python3-opencv) ;;
    --browser) packages+=(chromium) ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages present"
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
echo "install-deps.sh: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps.sh: done"
