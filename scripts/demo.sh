#!/usr/bin/env bash
# The main job: the simulated robot process and the Voila dashboard on the bundled sample
# building (or on MODEL.ifc, the first argument), bound to 127.0.0.1. Ctrl-C stops both.
set -euo pipefail
cd "$(dirname "$0")/.."
BIRS_EXTRAS="${BIRS_EXTRAS:-dashboard}" bash scripts/setup.sh
exec .venv/bin/birs demo "$@"
