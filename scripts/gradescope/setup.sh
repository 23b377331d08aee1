#!/usr/bin/env bash
# Gradescope autograder image set-up: runs once when the autograder is built (Ubuntu, as root).
# Upload a zip holding this file, run_autograder, and a vc10 source tree (or a wheel) in vc10/.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  python3 python3-pip python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 glslang-tools npm
python3 -m venv /opt/vc10
/opt/vc10/bin/pip install -q "${VC10_SOURCE:-$HERE/vc10}"
# gl-matrix 2.8.1, the version the course page loads, for the JavaScript tangent task (run_autograder
# points VC10_GL_MATRIX at it).
npm install --no-audit --no-fund --prefix /opt/vc10/js gl-matrix@2.8.1
/opt/vc10/bin/vc10 info
