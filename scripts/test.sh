#!/usr/bin/env bash
# Set up and run the linter and every test exactly as CI does. The browser tests drive Debian's
# chromium (Playwright cannot download its own browser here), installed on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
    echo "test: installing Debian's chromium for the browser tests" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
ruff check .
mypy birs_core birs_gui
python -m pytest "$@"
