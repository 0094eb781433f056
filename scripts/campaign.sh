#!/usr/bin/env bash
# The main job: a full simulated calibration campaign on its own ROS graph, end to end (bag under bags/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/venv.sh"
exec "$root/.venv/bin/scara-cpa" campaign "$@"
