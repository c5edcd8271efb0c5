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

python3 -m pytest
