#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs dependencies, builds, runs ctest.
#   tools/test.sh                 # Release build in ./build, every test
#   BUILD_DIR=b-asan tools/test.sh -DHANDRIG_SANITIZE=ON
#   TEST_ARGS="-LE web" tools/test.sh   # extra ctest arguments (here: leave out the browser tests)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# --with-web: the client acceptance tests (glTF-Validator, three.js in Chromium, draco3d, candied) run
# too; --with-blender: the headless Blender import test.
"$root/tools/setup.sh" --with-web --with-blender
"$root/tools/build.sh" "$@"
build="${BUILD_DIR:-$root/build}"
# shellcheck disable=SC2086  # TEST_ARGS is a list of ctest arguments
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "${TEST_JOBS:-2}" ${TEST_ARGS:-}
