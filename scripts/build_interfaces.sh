#!/usr/bin/env bash
# Build the ROS 2 interface packages BIRS needs and no wheel provides (ros2/README.md) into a
# prefix, by default the virtual environment .venv, where rclpy finds them: each folder named in
# ros2/PACKAGES, in that order, with plain CMake against the ROS 2 wheels installed there.
#
#   bash scripts/build_interfaces.sh [PREFIX]     (PYTHON: the prefix's interpreter, default PREFIX/bin/python)
#
# A package is skipped when a sourced system ROS 2 already has it (its ament index on
# AMENT_PREFIX_PATH), when the prefix's Python imports it from elsewhere (a wheel), or when this
# very definition was built into the prefix before (a stamp named by the hash of its folder).
# Needs cmake >= 3.21, gcc, g++ and Python's headers; they are installed from Debian when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$PWD"
prefix="$(realpath -m "${1:-.venv}")"
python="${PYTHON:-$prefix/bin/python}"
if [ ! -x "$python" ]; then
    echo "interfaces: no Python at $python (run scripts/setup.sh first)" >&2
    exit 1
fi
# the prefix whose ROS 2 wheels we build against: the interpreter's own
ros_prefix="$("$python" -c 'import sys; print(sys.prefix)')"
if ! "$python" -c 'import rclpy, rosidl_parser' 2>/dev/null; then
    exit 0  # no ROS 2 wheels (another Python than 3.11, or no ros2 extra): nothing to build against
fi

provided_elsewhere() {  # the package comes from a sourced ROS 2 or another install
    local pkg="$1" p
    IFS=: read -ra prefixes <<<"${AMENT_PREFIX_PATH:-}"
    for p in "${prefixes[@]}"; do
        if [ -n "$p" ] && [ "$(realpath -m "$p")" != "$prefix" ] && [ "$(realpath -m "$p")" != "$ros_prefix" ] \
            && [ -e "$p/share/ament_index/resource_index/packages/$pkg" ]; then
            echo "$p"
            return 0
        fi
    done
    if compgen -G "$prefix/.birs-interface-$pkg-*" >/dev/null; then
        return 1  # built here before, from another definition: build it again
    fi
    if [ -e "$prefix/share/$pkg/package.xml" ]; then
        echo "$prefix/share/$pkg"  # installed here by something else (a wheel)
        return 0
    fi
    local where
    where="$("$python" -c "import $pkg, os; print(os.path.dirname($pkg.__file__))" 2>/dev/null)" || return 1
    echo "$where"
}

need_tools() {
    local missing=()
    command -v cmake >/dev/null 2>&1 || missing+=(cmake)
    command -v gcc >/dev/null 2>&1 || missing+=(gcc)
    command -v g++ >/dev/null 2>&1 || missing+=(g++)
    "$python" -c 'import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' \
        || missing+=(python3-dev)
    if [ "${#missing[@]}" -gt 0 ]; then
        echo "interfaces: installing ${missing[*]} from Debian to build the ROS 2 interfaces" >&2
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
    fi
    local version
    version="$(cmake --version | sed -n 's/^cmake version \([0-9]*\.[0-9]*\).*/\1/p')"
    if ! printf '3.21\n%s\n' "$version" | sort -V -C; then
        echo "interfaces: cmake $version is older than 3.21, which rosidl needs" >&2
        exit 1
    fi
}

checked_tools=0
while read -r pkg; do
    case "$pkg" in '' | '#'*) continue ;; esac
    digest="$(cd ros2 && find cmake "$pkg" -type f -print0 | sort -z | xargs -0 sha1sum | sha1sum | cut -c1-12)"
    stamp="$prefix/.birs-interface-$pkg-$digest"
    if [ -e "$stamp" ]; then
        continue
    fi
    if where="$(provided_elsewhere "$pkg")"; then
        echo "interfaces: $pkg is provided by $where: not built" >&2
        continue
    fi
    if [ "$checked_tools" = 0 ]; then
        need_tools
        checked_tools=1
    fi
    began=$SECONDS
    echo "interfaces: building the ROS 2 interface package $pkg (ros2/$pkg) into $prefix; under a minute on 2 cores, once" >&2
    build="$(mktemp -d "${TMPDIR:-/tmp}/birs-$pkg.XXXXXX")"
    log="$build/build.log"
    paths="$prefix:$ros_prefix"
    if ! (
        export AMENT_PREFIX_PATH="$paths${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
        export CMAKE_PREFIX_PATH="$paths${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
        export PATH="$(dirname "$python"):$PATH"
        export LD_LIBRARY_PATH="$prefix/lib:$ros_prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
        cmake -S "$repo/ros2/$pkg" -B "$build" -DCMAKE_INSTALL_PREFIX="$prefix" -DPython3_EXECUTABLE="$python" \
            -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF
        cmake --build "$build" -j"$(nproc)"
        cmake --install "$build"
    ) >"$log" 2>&1; then
        tail -30 "$log" >&2
        echo "interfaces: building $pkg failed; the whole log is $log" >&2
        exit 1
    fi
    rm -f "$prefix"/.birs-interface-"$pkg"-*
    touch "$stamp"
    rm -rf "$build"
    echo "interfaces: $pkg built in $((SECONDS - began)) s" >&2
done <ros2/PACKAGES
