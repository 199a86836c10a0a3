#!/usr/bin/env bash
# Set up everything pyslick needs on a fresh Debian machine, idempotently:
# gfortran (apt-get, when missing), a virtual environment with the Python packages
# from PyPI, and the build: ./build/slick_sph and the pyslick extension (an editable
# install whose meson build directory is ./build).
#
# The virtual environment lives outside the source tree (meson refuses numpy headers
# that sit inside it): $PYSLICK_VENV, by default ~/.venvs/pyslick.
# PYSLICK_PRECISION=single or mixed builds that precision (meson option precision;
# default double).
# PYSLICK_NATIVE=1 compiles for this machine's processor (meson option native; about
# 5 % faster here, docs/performance.md); the default build runs on any x86-64.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${PYSLICK_VENV:-$HOME/.venvs/pyslick}
cd "$root"

if ! command -v gfortran >/dev/null 2>&1; then
  echo "setup: installing gfortran with apt-get"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq gfortran >/dev/null
fi

python=${PYTHON:-python3}
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating the virtual environment $venv"
  mkdir -p "$(dirname "$venv")"
  "$python" -m venv "$venv"
fi
export PATH="$venv/bin:$PATH"

echo "setup: installing Python packages"
python -m pip install -q --disable-pip-version-check -r requirements-dev.txt

echo "setup: building slick_sph and the pyslick extension into ./build"
native=false
[ "${PYSLICK_NATIVE:-0}" = "1" ] && native=true
precision=${PYSLICK_PRECISION:-double}
python -m pip install -q --disable-pip-version-check --no-build-isolation \
  -Cbuild-dir=build -Csetup-args=-Dnative=$native -Csetup-args=-Dprecision=$precision -e .
test -x build/slick_sph
echo "setup: done (activate with: source $venv/bin/activate)"
