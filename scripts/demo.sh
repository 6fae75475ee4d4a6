#!/usr/bin/env bash
# The main job on the bundled sample building (or MODEL.ifc given as first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
BIRS_EXTRAS="${BIRS_EXTRAS:-dashboard}" bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
model="${1:-$(birs sample)}"
echo "== building model: $model"
birs extract "$model"
