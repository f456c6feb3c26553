#!/usr/bin/env bash
# Installs every Debian package sonarmap needs to build, test and benchmark.
# Idempotent and non-interactive: safe to run on every CI run and every quick start.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libtbb-dev                    # core: linear algebra, threads
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  libcli11-dev                                # command line
  libyaml-cpp-dev nlohmann-json3-dev          # config, dataset.yaml, JSON outputs
  libpng-dev                                  # polar images
  libdeflate-dev                              # fast inflate for reading grey sonar PNGs (libpng stays the reference; docs/performance.md §11)
  libxxhash-dev                               # XXH3: the map file's checksums (format version 2, docs/map.md)
  libopenvdb-dev libboost-iostreams-dev liboctomap-dev  # map file formats (OpenVDB needs Boost.Iostreams)
  libgeographiclib-dev                        # lat/lon -> local tangent plane
  libembree-dev libassimp-dev                 # simulator ray casting, meshes
  clang libclang-rt-14-dev                    # libFuzzer targets
  python3 python3-numpy                       # checks of .npy outputs in tests; the Python module's arrays
  python3-dev pybind11-dev python3-pybind11   # the sonarmap Python module (python/, docs/python.md)
  python3-pytest                              # its tests (python/tests, run through CTest)
  python3-matplotlib                          # the Python example's slice plot (tested headless)
  libompl-dev                                 # plan_ompl: OMPL's planners, compared with the grid planner (optional component)
  nodejs chromium                             # report.html: esbuild bundles three.js; browser test (headless Chromium)
  # ROS 1 (ros/: bags, sonarmap_node and its roscore tests); the build skips ros/ without them.
  libroscpp-dev librosbag-dev libtf2-ros-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev
  libvisualization-msgs-dev libstd-srvs-dev libdiagnostic-msgs-dev ros-core
  python3-genmsg python3-gencpp               # gencpp: C++ headers of ros/msg (marine_acoustic_msgs)
  python3-std-srvs python3-diagnostic-msgs    # rosservice call ~stats/~save_map and rostopic echo /diagnostics in the roscore tests
  python3-sensor-msgs python3-visualization-msgs  # rostopic hz on the map topics in ros/bench/node_latency.sh; rostopic echo ~esdf_slice
  python3-nav-msgs                            # rosservice call ~plan (nav_msgs/GetPlan) in ros.script.node_esdf_plan
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm comes with Debian's nodejs as its own package; some machines ship a Node.js that bundles it.
if ! command -v npm >/dev/null; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends npm
fi
# The report's page script (three.js, bundled by esbuild) and its browser test (playwright-core, a
# version that runs on Debian 12's Node.js 18): versions pinned by web/package-lock.json.
WEB="$(cd "$(dirname "$0")/../web" && pwd)"
if [ ! -d "$WEB/node_modules/three" ] || [ "$WEB/package-lock.json" -nt "$WEB/node_modules/.package-lock.json" ]; then
  npm ci --prefix "$WEB" --no-audit --no-fund --loglevel=error
fi
