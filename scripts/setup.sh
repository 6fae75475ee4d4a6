#!/usr/bin/env bash
# Set BIRS up on a fresh machine: a virtualenv in .venv with the package and the extras named
# in $BIRS_EXTRAS (default "test,dashboard,ros2"). Safe to run again: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${BIRS_EXTRAS:-test,dashboard,ros2}"
python="${PYTHON:-python3}"
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    echo "setup: BIRS needs Python 3.11 or newer ($python is $("$python" --version 2>&1))" >&2
    exit 1
fi
if [ ! -x .venv/bin/python ]; then
    echo "setup: creating the virtual environment .venv (first start only)" >&2
    if ! "$python" -m venv .venv 2>/dev/null; then
        echo "setup: installing python3-venv" >&2
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
        "$python" -m venv .venv
    fi
fi
stamp=".venv/.birs-installed-$(sha1sum pyproject.toml | cut -c1-12)-${extras//,/-}"
if [ ! -e "$stamp" ]; then
    began=$SECONDS
    echo "setup: step 1 of 2: installing BIRS and what it needs (${extras}) into .venv; a few minutes the first time, then never again" >&2
    .venv/bin/python -m pip install -q --upgrade pip
    .venv/bin/python -m pip install -q -e ".[${extras}]"
    echo "setup: installed in $((SECONDS - began)) s; step 2 of 2: compiling the robot's fast code once" >&2
    if .venv/bin/python -m pip show -q lark-parser >/dev/null 2>&1; then
        # the ROS 2 wheels' rosidl parser pulls in lark-parser 0.12, which installs over the same
        # lark/ package as lark 1.x that ifcopenshell needs; nothing at run time needs the old one
        .venv/bin/python -m pip install -q --force-reinstall --no-deps "$(.venv/bin/python -m pip show lark | sed -n 's/^Version: /lark==/p')"
    fi
    # numba compiles the planner's and the navigation's kernels on their first call and caches
    # them beside the code: do it now, once, rather than in the robot's first plan (birs_core/robot/warmup.py)
    .venv/bin/python -m birs_core.robot.warmup
    touch "$stamp"
fi
if [[ ",$extras," == *",ros2,"* ]]; then
    # tf2_msgs (and the other interfaces in ros2/PACKAGES) have no wheel: build them into .venv,
    # once, unless a sourced ROS 2 has them (scripts/build_interfaces.sh says which and how long)
    bash scripts/build_interfaces.sh .venv
fi
