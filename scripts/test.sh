#!/usr/bin/env bash
# Set up and run every test (and the linter) exactly as CI does.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
ruff check .
python -m pytest "$@"
