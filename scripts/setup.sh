#!/usr/bin/env bash
# Installs whatever is missing (Debian 12, Python 3.11, as root) and builds bezga into the
# current Python. Idempotent, and quick when everything is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

debian_packages=(g++ cmake libeigen3-dev liborocos-kdl-dev libfcl-dev libgtest-dev libbenchmark-dev libxsimd-dev
                 libkdl-parser-dev liburdfdom-dev libtinyxml2-dev libconsole-bridge-dev)
missing=()
for package in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

python=${PYTHON:-python3}
# Build tools for the extension (present on most machines; installed from PyPI if not).
if ! "$python" -c "import scikit_build_core, pybind11, ninja" 2>/dev/null; then
  "$python" -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.10" ninja
fi
# The package itself with its test extras; editable, so the checkout is what runs. The build
# folder build/<wheel tag> is kept, so a rebuild only compiles what changed.
log=$(mktemp)
if ! "$python" -m pip install -q --no-build-isolation --disable-pip-version-check -e ".[test]" >"$log" 2>&1; then
  cat "$log"
  exit 1
fi
rm -f "$log"
"$python" -c "import bezga; print('setup: bezga', bezga.__version__, 'ready, IK kernel:', bezga.simd_variant())"
