#!/usr/bin/env bash
# Installs whatever is missing (Debian 12, as root) and builds bezga into the project's own
# virtual environment .venv (made from Debian's /usr/bin/python3, so it works whether the
# `python3` on PATH is Debian's, a pyenv one or another). Idempotent, and quick when everything
# is already there. One line per step, so a long step is never silent.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step line carries the UTC time, so a slow step shows in a CI log.
step() { echo "setup: [$(date -u +%H:%M:%S)] $*"; }

# Compilers and C++ libraries, plus what a venv with an extension build needs on Debian
# (python3-venv brings ensurepip, python3-dev the headers). liburdfdom-dev/libkdl-parser-dev: robot import
# (librosconsole-dev: kdl_parser's log, routed away from stderr).
# libassimp-dev: mesh files. clang-format: the C++ style check of scripts/test.sh.
debian_packages=(g++ cmake ninja-build libeigen3-dev liborocos-kdl-dev libfcl-dev libgtest-dev
                 libbenchmark-dev libxsimd-dev liburdfdom-dev libkdl-parser-dev libtinyxml2-dev libconsole-bridge-dev
                 librosconsole-dev libassimp-dev
                 clang-format python3 python3-venv python3-dev)
missing=()
for package in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  step "updating the apt package lists"
  apt-get update -qq
  step "installing ${#missing[@]} Debian packages (a few minutes on a fresh machine): ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  step "Debian packages present"
fi

# The base interpreter: Debian's by default (BEZGA_PYTHON overrides, e.g. on another distribution).
base_python=${BEZGA_PYTHON:-/usr/bin/python3}
venv=.venv
if ! "$venv/bin/python" -c "import sys" 2>/dev/null; then
  step "creating the virtual environment $venv from $base_python ($("$base_python" --version 2>&1))"
  rm -rf "$venv"
  "$base_python" -m venv "$venv"
else
  step "virtual environment $venv present ($("$venv/bin/python" --version 2>&1))"
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check)

# Build tools for the extension (ninja comes from Debian's ninja-build).
if ! "$venv/bin/python" -c "import scikit_build_core, pybind11" 2>/dev/null; then
  step "installing the build tools into $venv (scikit-build-core, pybind11)"
  "${pip[@]}" install -q "scikit-build-core>=0.10" "pybind11>=2.10"
fi

# The package itself with its test extras; editable, so the checkout is what runs. The build
# folder build/release is kept, so a rebuild only compiles what changed. The stamp skips
# pip altogether when no build input changed since the last successful install (and the folder,
# which scripts/test.sh builds the C++ suite in too, is there).
# The editable install maps each Python module to its file, so a module added, moved or removed
# needs a reinstall too: the stamp holds the list of modules it was made with.
stamp=$venv/.bezga-installed
build_inputs=(cpp cmake CMakeLists.txt pyproject.toml)
modules=$(find python -name '*.py' | LC_ALL=C sort | md5sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$modules" ] && [ -f build/release/CMakeCache.txt ] \
   && [ -z "$(find "${build_inputs[@]}" -newer "$stamp" -print -quit)" ] \
   && "$venv/bin/python" -c "import bezga._core" 2>/dev/null; then
  step "bezga up to date in $venv"
else
  step "building bezga and installing it with its test extras into $venv (a few minutes the first time, then only what changed)"
  log=$(mktemp)
  if ! "${pip[@]}" install -q --no-build-isolation -e ".[test]" >"$log" 2>&1; then
    cat "$log"
    exit 1
  fi
  rm -f "$log"
  echo "$modules" >"$stamp"
fi
"$venv/bin/python" -c "import bezga; print('setup: bezga', bezga.__version__, 'ready in .venv, IK kernel:', bezga.simd_variant())"
