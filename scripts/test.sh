#!/usr/bin/env bash
# Every test: set-up (scripts/setup.sh), the style checks (clang-format, ruff, mypy), the C++ suite under
# ctest, then pytest in the project's virtual environment .venv. BEZGA_SANITIZERS=1 adds the C++ suite
# under ASan+UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Each step line carries the UTC time, so a slow step shows in a CI log.
step() { echo "test: [$(date -u +%H:%M:%S)] $*"; }

# Style first: quick, and a finding fails the run like a failing test.
step "checking the C++ format (clang-format, .clang-format)"
find cpp tests bench examples fuzz \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' \) -print0 \
  | xargs -0 clang-format --dry-run --Werror
step "checking the Python format and lint (ruff, pyproject.toml [tool.ruff])"
python_trees=(python tests bench fuzz examples)
.venv/bin/ruff format --check --quiet "${python_trees[@]}"
.venv/bin/ruff check --quiet "${python_trees[@]}"
step "checking the package's types (mypy, pyproject.toml [tool.mypy], bezga._core through its stub _core.pyi)"
.venv/bin/mypy

# The C++ suite and the benchmark programs are built in the extension's own build folder
# (pyproject.toml's build-dir, configured by scripts/setup.sh's pip install): the core library is
# compiled once for both. Configuring it again with the tests and benchmarks on keeps its
# generator, compiler and flags; a later pip install turns them off again without rebuilding the core.
jobs=${BEZGA_JOBS:-2}
tree=build/release
step "building the C++ suite and the benchmark programs ($tree)"
cmake -S . -B "$tree" -DBEZGA_BUILD_TESTS=ON -DBEZGA_BUILD_BENCH=ON >/dev/null
cmake --build "$tree" -j "$jobs"
step "running the C++ suite (ctest)"
ctest --test-dir "$tree" --output-on-failure -j "$jobs"

# On request (BEZGA_SANITIZERS=1), the same C++ suite under AddressSanitizer +
# UndefinedBehaviorSanitizer, in its own folder: a full second build of the core and the suite,
# about 20 minutes on two cores, so not part of every run. -O1 -g1: full sanitizer checks and stacks
# with file and line; -g1 (line tables, no variable locations) because GCC's variable tracking on
# the large SIMD kernel functions under -g took most of this build. BEZGA_SIMD=scalar: the SIMD
# kernels are left out of this tree (the batch calls run the scalar solvers they are tested
# against): under the sanitizers one kernel file alone took over 90 minutes of CPU to compile,
# even for the one native variant. The kernels are tested against the scalar solvers in ctest.
if [ "${BEZGA_SANITIZERS:-0}" = 1 ]; then
  sanitizer_args=(-G Ninja -DCMAKE_UNITY_BUILD=ON)
  command -v ccache >/dev/null && sanitizer_args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  step "building the C++ suite under ASan+UBSan (build/asan)"
  cmake -S . -B build/asan "${sanitizer_args[@]}" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -DNDEBUG" \
    -DBEZGA_SANITIZE=ON -DBEZGA_SIMD=scalar -DBEZGA_BUILD_BENCH=OFF >/dev/null
  cmake --build build/asan -j "$jobs"
  step "running the C++ suite under ASan+UBSan"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j "$jobs" -E installed_package_example
fi

step "running pytest"
.venv/bin/python -m pytest --durations=25
step "every check and test passed"
