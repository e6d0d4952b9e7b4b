#!/usr/bin/env bash
# Installs the Debian packages drape needs to build and test. Idempotent; run as root
# (or with sudo available) on Debian 12. Set DRAPE_SKIP_APT=1 to skip it entirely.
set -euo pipefail

packages=(
  build-essential cmake pkg-config       # compiler and build
  libeigen3-dev                          # sim/: linear algebra
  libtomlplusplus-dev                    # scene files (TOML)
  libcli11-dev                           # command line
  nlohmann-json3-dev                     # manifest.json
  libyaml-dev                            # body measurement files (GarmentCode's YAML)
  libtinyobjloader-dev                   # reading OBJ caches
  libassimp-dev                          # body meshes (OBJ, STL, PLY, glTF, FBX, COLLADA, DXF)
  libosmesa6-dev                         # headless OpenGL (Mesa llvmpipe through OSMesa)
  libpng-dev                             # PNG frames
  libstb-dev                             # fabric texture images (stb_image: PNG, JPEG, ...)
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev  # MP4 (H.264 via libx264)
  libgtest-dev libbenchmark-dev          # tests and benchmarks
  clang-14 libclang-rt-14-dev            # the readers' fuzz harnesses (libFuzzer, ASan, UBSan)
  slurm-wlm munge                        # the Slurm executor's test: a single-node cluster (tests/slurm/)
)

if [ "${DRAPE_SKIP_APT:-0}" = 1 ]; then
  echo "setup: DRAPE_SKIP_APT=1, not installing packages" >&2
  exit 0
fi

# nothing to do when every package is already installed
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present" >&2
  exit 0
fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
echo "setup: installing ${missing[*]}" >&2
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
