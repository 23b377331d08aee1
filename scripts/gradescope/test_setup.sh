#!/usr/bin/env bash
# Check setup.sh and run_autograder the way Gradescope uses them, in a clean root file system:
# a minimal Debian 12 made by debootstrap (Gradescope's default image is Ubuntu 22.04; no Ubuntu
# archive or container registry is reachable from vc10's machines, and the two share the steps
# that matter: apt-get, python3-venv, pip, npm). As root:
#
#     bash scripts/gradescope/test_setup.sh [ROOT]        (default ROOT: /var/tmp/vc10root)
#
# Lays out /autograder as Gradescope does (source/ = the zip `vc10 gradescope build` writes:
# setup.sh, run_autograder, a vc10 wheel, the course's assets; submission/ = a student's exercise
# folder; submission_metadata.json), runs setup.sh, then run_autograder twice (the first grade and
# the second, timed), and checks that results.json is valid and scores the submission as expected.
set -euo pipefail
ROOT="${1:-/var/tmp/vc10root}"
REPO="$(cd "$(dirname "$0")/../.." && pwd)"
[ "$(id -u)" -eq 0 ] || { echo "test_setup.sh: run as root (debootstrap, chroot)"; exit 2; }
if [ ! -x "$ROOT/usr/bin/apt-get" ]; then
  command -v debootstrap >/dev/null || apt-get install -y -qq debootstrap
  debootstrap --variant=minbase bookworm "$ROOT" http://deb.debian.org/debian
fi
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
# This machine reaches the registries through an egress proxy with its own certificate authority:
# carry the authority into the root (ca-certificates, which setup.sh's apt-get brings, adds it to
# the bundle) and point pip and npm at the bundle, as the host does.
mkdir -p "$ROOT/usr/local/share/ca-certificates"
cp /usr/local/share/ca-certificates/*.crt "$ROOT/usr/local/share/ca-certificates/" 2>/dev/null || true
NET_ENV=(PIP_CERT=/etc/ssl/certs/ca-certificates.crt NODE_EXTRA_CA_CERTS=/etc/ssl/certs/ca-certificates.crt
         REQUESTS_CA_BUNDLE=/etc/ssl/certs/ca-certificates.crt SSL_CERT_FILE=/etc/ssl/certs/ca-certificates.crt)
rm -rf "$ROOT/autograder"
mkdir -p "$ROOT/autograder/source" "$ROOT/autograder/submission" "$ROOT/autograder/results"
# The zip a course uploads, built by the one command (`vc10 gradescope build`), unpacked where
# Gradescope unpacks it.
VC10_BIN="${VC10_BIN:-$REPO/.venv/bin/vc10}"
"$VC10_BIN" gradescope build --assets "$REPO/../shared/exercise" --out "$ROOT/autograder.zip"
python3 -c "import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])" \
  "$ROOT/autograder.zip" "$ROOT/autograder/source"
chmod +x "$ROOT/autograder/source/setup.sh" "$ROOT/autograder/source/run_autograder"
cp -r "$REPO/tests/submissions/bad_skybox_ignored/." "$ROOT/autograder/submission/"
echo '{"id": 1, "users": [{"name": "Ada Lovelace", "id": 7}]}' > "$ROOT/autograder/submission_metadata.json"

mounted=()
for fs in proc sys dev; do
  mkdir -p "$ROOT/$fs"
  if mount --bind "/$fs" "$ROOT/$fs" 2>/dev/null; then mounted+=("$ROOT/$fs"); fi
done
cleanup() { for m in "${mounted[@]}"; do umount -l "$m" 2>/dev/null || true; done; }
trap cleanup EXIT

chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin sh -c \
  'command -v update-ca-certificates >/dev/null && update-ca-certificates >/dev/null || true'
chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root "${NET_ENV[@]}" bash -c \
  'cd /autograder/source && bash setup.sh'
for run in first second; do
  start=$(date +%s.%N)
  chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root bash -c \
    'cd /autograder/source && bash run_autograder' >/dev/null
  echo "test_setup.sh: $run grade $(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$start" "$(date +%s.%N)") s"
done
chroot "$ROOT" /opt/vc10/bin/python - <<'PY'
import json
from vc10.grading import gradescope
data = json.load(open("/autograder/results/results.json"))
problems = gradescope.validate(data)
assert not problems, problems
status = {t["name"]: t["status"] for t in data["tests"]}
print("score", data["score"], status)
assert data["score"] == 75 and status["Task 4: Reflection"] == "failed", data["output"]
assert data["output"].startswith("Graded for Ada Lovelace."), data["output"]
assert status["Task 3: Tangents (JavaScript)"] == "passed", "gl-matrix from setup.sh's npm install"
print("test_setup.sh: setup.sh and run_autograder work in a clean root")
PY
