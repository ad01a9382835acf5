#!/usr/bin/env bash
# ctest's `python_bindings` test (label `python`): the pytest suite in this folder against the
# module in the build tree. Skips (exit 77), saying why, where the module or pytest is missing;
# fails instead under HANDRIG_REQUIRE_PYTHON=1 (CI).
#   run_pytest.sh PYTHON MODULE_DIR HANDRIG_BIN BUILD_DIR
set -euo pipefail
python="$1" module_dir="$2" handrig_bin="$3" build_dir="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
skip() {
  if [ "${HANDRIG_REQUIRE_PYTHON:-0}" = 1 ]; then
    echo "FAIL: $1, and HANDRIG_REQUIRE_PYTHON=1" >&2
    exit 1
  fi
  echo "SKIP: $1"
  exit 77
}
[ -x "$python" ] || command -v "$python" >/dev/null 2>&1 || skip "no Python interpreter ($python)"
compgen -G "$module_dir/handrig*.so" >/dev/null ||
  skip "the handrig module is not built (pybind11 not found: tools/setup.sh installs python3-pybind11)"
"$python" -c 'import pytest, numpy' 2>/dev/null || skip "$python has no pytest or NumPy (tools/setup.sh installs python3-pytest, python3-numpy)"
export PYTHONPATH="$module_dir${PYTHONPATH:+:$PYTHONPATH}" HANDRIG_BIN="$handrig_bin" HANDRIG_BUILD_DIR="$build_dir"
# -p no:cacheprovider: no .pytest_cache in the source tree.
exec "$python" -m pytest -q -p no:cacheprovider -rs "$here"
