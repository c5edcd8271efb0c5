#!/usr/bin/env bash
# The 1-D search IK before and after a change, in one run (bench/search_ik_before_after.cpp):
#   taskset -c 0 env OMP_NUM_THREADS=1 bash bench/search_ik_before_after.sh BEFORE_COMMIT [N] [TIMED]
# BEFORE_COMMIT's cpp/src/kinematics/ik_search.cpp against the working tree's, N configurations per
# arm for the miss counts and the comparison of the answers (default 10000), the first TIMED of them
# timed (default 1000). Links the core library of the extension's build folder (BEZGA_BUILD, default
# build/release, which scripts/setup.sh builds).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
before="${1:?usage: search_ik_before_after.sh BEFORE_COMMIT [N] [TIMED]}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
git -C "$root" show "$before:cpp/src/kinematics/ik_search.cpp" > "$work/ik_search_before.cpp"
build="${BEZGA_BUILD:-$root/build/release}"
libs="$(sed -n 's/^ *LINK_LIBRARIES = //p' "$build/build.ninja" | grep -m1 libbezga.a |
  sed 's#cpp/libbezga.a##; s#[^ ]*libgtest[^ ]*##g')"
# shellcheck disable=SC2086
c++ -O3 -DNDEBUG -std=c++17 -fopenmp -I"$root/cpp/include" -I"$root/cpp/src" -isystem /usr/include/eigen3 \
  -DBEZGA_SOURCE_DIR="\"$root\"" -DBEFORE_SOURCE="\"$work/ik_search_before.cpp\"" \
  -DAFTER_SOURCE="\"$root/cpp/src/kinematics/ik_search.cpp\"" "$root/bench/search_ik_before_after.cpp" \
  -o "$work/search_ik_before_after" "$build/cpp/libbezga.a" $libs
echo "load $(cut -d' ' -f1-3 /proc/loadavg), before $before, after the working tree"
"$work/search_ik_before_after" "${2:-10000}" "${3:-1000}"
