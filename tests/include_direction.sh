#!/usr/bin/env bash
# The direction of the house (docs/architecture.md): core <- engine <- compute, core <- io, and
# tools on top. Fails, naming each file:line, when a folder includes one it may not. The build
# refuses such an include in what a library compiles (cmake/Layers.cmake, ctest include_roots.*);
# this grep also sees the headers of a lower folder that only tools/ or tests/ compile.
# Usage: include_direction.sh SOURCE_DIR
set -euo pipefail
root="${1:?usage: include_direction.sh SOURCE_DIR}"
cd "$root"

# folder: the folders it may not include.
rules=(
  "core:compute io engine tools"
  "engine:compute io tools"
  "compute:io tools"
  "io:compute engine tools"
)

bad=0
for rule in "${rules[@]}"; do
  folder="${rule%%:*}"
  if [ ! -d "$folder" ]; then
    echo "include_direction: no folder $root/$folder" >&2
    exit 1
  fi
  for forbidden in ${rule#*:}; do
    # Directives only (a commented-out include does not count), quoted or angled.
    hits=$(grep -rnE --include='*.h' --include='*.hpp' --include='*.cpp' --include='*.cc' --include='*.inl' \
             "^[[:space:]]*#[[:space:]]*include[[:space:]]*[\"<]$forbidden/" "$folder" || true)
    if [ -n "$hits" ]; then
      while IFS= read -r hit; do
        echo "$hit   <- $folder/ may not include $forbidden/"
      done <<< "$hits"
      bad=1
    fi
  done
done

if [ "$bad" != 0 ]; then
  echo "include_direction: includes against the direction above (docs/architecture.md); move the shared type into core/ or the call up a level" >&2
  exit 1
fi
echo "include_direction: core, engine, compute and io include only what docs/architecture.md allows"
