#!/usr/bin/env bash
# Creates .venv/ at the repository root from requirements.lock (again whenever the lock or setup.py
# changes) and installs the package into it, editable. Sourced by the other scripts.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
stamp="$venv/.installed-from"
python="${PYTHON:-python3}"
want="$(cat "$root/requirements.lock" "$root/setup.py" "$root/setup.cfg" | sha256sum | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  if ! "$python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
    echo "scripts/venv.sh: error: $python is not Python 3.11, which the pinned ROS 2 wheels need: set PYTHON to a python3.11" >&2
    exit 2
  fi
  echo "setting up $venv from requirements.lock (once) ..." >&2
  rm -rf "$venv"
  "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install -qq --disable-pip-version-check -r "$root/requirements.lock"
  "$venv/bin/python" -m pip install -qq --disable-pip-version-check --no-deps --no-build-isolation -e "$root"
  echo "$want" > "$stamp"
fi
