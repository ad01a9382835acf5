#!/usr/bin/env bash
# Installs handrig's build and test dependencies from Debian 12's apt (idempotent).
# Usage: tools/setup.sh [--with-web] [--with-blender]   (--with-web also installs Chromium + npm
# test tools; --with-blender Debian's Blender 3.4 for the headless Blender acceptance test)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
with_web=0
with_blender=0
for arg in "$@"; do
  case "$arg" in
    --with-web) with_web=1 ;;
    --with-blender) with_blender=1 ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config git clang libclang-rt-14-dev
  mesa-vulkan-drivers libvulkan-dev vulkan-validationlayers vulkan-tools
  glslang-tools
  libglm-dev libdraco-dev draco libeigen3-dev libmeshoptimizer-dev
  libcgal-dev libgmp-dev libmpfr-dev  # CGAL: only the tests' exact alpha shape (tests/alpha_shape.cpp)
  libgtest-dev libgmock-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libcairo2-dev libboost-dev libssl-dev
  can-utils ccache
)
# External test hands (tools/testhands): MakeHuman's base human and assimp to export it to OBJ.
packages+=(assimp-utils assimp-testmodels)
# SocketCAN on a real kernel for the `uml` tests: User-Mode Linux (a 6.1 kernel with vcan and
# vxcan modules, run as an ordinary process) and insmod to load them.
packages+=(user-mode-linux kmod)
# Scale-out tests (label `scaleout`): a one-node Slurm cluster started by the test itself (its own
# munged, slurmctld and slurmd as the current user) and GNU parallel, running docs/batch.md.
packages+=(slurmctld slurmd slurm-client munge parallel)
# Text in the figures' PNGs (cairo's "sans" face).
packages+=(fonts-dejavu-core)
# The Python module (tools/python, README "Python"): pybind11, NumPy and pytest for Debian's python3.
packages+=(python3-dev python3-pybind11 python3-numpy python3-pytest)
# Node.js may come from outside Debian (e.g. NodeSource): only ask apt when it is missing.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
# Client acceptance tests (tests/web): headless Chromium from Debian, driven by playwright-core.
if [ "$with_web" -eq 1 ]; then packages+=(chromium); fi
# The Blender acceptance test (tests/blender): Debian's blender (3.4, with its glTF and BVH
# importers; about 120 MB), run headless, and NumPy, which its glTF importer imports but the
# package does not depend on. Without them the test skips and says so.
if [ "$with_blender" -eq 1 ]; then packages+=(blender python3-numpy); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  # The tests start their own daemons; the system's munge and slurm services must not be started
  # by the packages' install scripts (they would run, or fail, with Debian's default config).
  # invoke-rc.d asks policy-rc.d, under systemd as well; an existing policy (Docker's) is kept.
  policy=""
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    policy=/usr/sbin/policy-rc.d
    printf '#!/bin/sh\ncase "$1" in munge|slurmd|slurmctld) exit 101 ;; esac\nexit 0\n' | $SUDO tee "$policy" >/dev/null
    $SUDO chmod 755 "$policy"
  fi
  status=0
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" || status=$?
  if [ -n "$policy" ]; then $SUDO rm -f "$policy"; fi
  [ "$status" -eq 0 ] || exit "$status"
else
  echo "setup: all apt packages present"
fi

# The browser viewer's three.js (embedded into handrig at build time: tools/viewer/README.md),
# pinned by tools/viewer/package-lock.json; npm ci only when the installed copy differs.
viewer="$here/tools/viewer"
lock_three() { node -e 'const p = require(process.argv[1]); console.log((p.packages?.["node_modules/three"] ?? p).version)' "$1" 2>/dev/null || true; }
want_three="$(lock_three "$viewer/package-lock.json")"
if [ -n "$want_three" ] && [ "$want_three" = "$(lock_three "$viewer/node_modules/three/package.json")" ] &&
   [ -f "$viewer/node_modules/three/build/three.module.min.js" ] &&
   [ -f "$viewer/node_modules/three/examples/jsm/libs/draco/gltf/draco_decoder.wasm" ]; then
  echo "setup: three $want_three present in tools/viewer"
else
  echo "setup: npm ci in tools/viewer"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
fi

# IWER's WebXR hand poses (tools/testhands/iwer), pinned by its package-lock.json: only to
# re-export iwer_hand_poses.json (committed) with export_poses.mjs.
iwer="$here/tools/testhands/iwer"
if [ -f "$iwer/node_modules/iwer/package.json" ] &&
   [ "$(node -p 'require(process.argv[1]).version' "$iwer/node_modules/iwer/package.json" 2>/dev/null)" = \
     "$(node -p 'require(process.argv[1]).packages["node_modules/iwer"].version' "$iwer/package-lock.json" 2>/dev/null)" ]; then
  echo "setup: iwer present in tools/testhands/iwer"
else
  echo "setup: npm ci in tools/testhands/iwer"
  (cd "$iwer" && npm ci --no-audit --no-fund --loglevel=error --ignore-scripts)
fi

# JS test tools (gltf-validator, three, draco3d, playwright-core), pinned by package-lock.json.
if [ "$with_web" -eq 1 ]; then
  echo "setup: npm ci in tests/web"
  (cd "$here/tests/web" && npm ci --no-audit --no-fund --loglevel=error)
fi
