#!/usr/bin/env bash
# Set everything up, run the paper's CR = 0.92 case with the executable, then the paper's
# results with the Python package: the CR sweep on the rigid plane under the full
# gravity of Eq. 2 and under the buoyancy-reduced gravity of Fay's law, and the floating
# and circular slicks (the oil on moving water) beside them, with Table 2 of the four
# models and Figure 6 of their D(t) against Fay's laws in runs/paper-models/ (README.md
# says how long it takes).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${PYSLICK_VENV:-$HOME/.venvs/pyslick}
bash "$root/scripts/setup.sh"
cd "$root"
./build/slick_sph cases/cr092.nml
"$venv/bin/python" -m pyslick paper --quiet
