#!/usr/bin/env bash
# Every test: set-up (scripts/setup.sh), the C++ suite under ctest, then pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B build/ctest "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DBEZGA_BUILD_BENCH=ON >/dev/null
cmake --build build/ctest -j 2
ctest --test-dir build/ctest --output-on-failure -j 2

# The same C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own folder.
# BEZGA_SKIP_SANITIZERS=1 skips it for a quick local run.
if [ "${BEZGA_SKIP_SANITIZERS:-0}" != 1 ]; then
  cmake -S . -B build/asan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBEZGA_SANITIZE=ON -DBEZGA_BUILD_BENCH=OFF >/dev/null
  cmake --build build/asan -j 2
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j 2 -E installed_package_example
fi

python3 -m pytest
