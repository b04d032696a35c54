#!/bin/sh
# Sets up the Python venv the third-party Create 2 client test uses (pycreate2 and pyserial from
# PyPI), in $EMSS_PYCREATE2_VENV or the checkout's .tools/pycreate2-venv (`npm test` runs it). Then:
#   cargo test -p emss-sim --test create2_clients
set -e
VENV="${EMSS_PYCREATE2_VENV:-$(dirname "$0")/../../../.tools/pycreate2-venv}"
python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet pycreate2==0.8.0 pyserial==3.5
echo "pycreate2 venv ready: $VENV/bin/python"
