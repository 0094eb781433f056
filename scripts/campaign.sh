#!/usr/bin/env bash
# The main job: a full calibration on the paper's data and on a simulated campaign, end to end.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/venv.sh"
exec "$root/.venv/bin/scara-cpa" demo "$@"
