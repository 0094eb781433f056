#!/usr/bin/env bash
# Creates .venv/ at the repository root from requirements.lock (again whenever the lock changes)
# and installs the package into it, editable (again whenever setup.py or setup.cfg changes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
python="${PYTHON:-python3}"
pip=("$venv/bin/python" -m pip install -qq --disable-pip-version-check)
UV_VERSION="0.13.15"
# uv, pinned, in a cache of its own (installed there once by pip); prints its path, or fails.
uv_of() {
  local home="${XDG_CACHE_HOME:-$HOME/.cache}/scara_cpa_ros/uv-$UV_VERSION"
  if [ ! -x "$home/bin/uv" ]; then
    rm -rf "$home"
    "$1" -m pip install -qq --disable-pip-version-check --target "$home" "uv==$UV_VERSION" >/dev/null 2>&1 || return 1
  fi
  "$home/bin/uv" --version >/dev/null 2>&1 && echo "$home/bin/uv"
}
# The lock's hash, and how it is installed (a .venv made before its bytecode was compiled is made again).
lock="$(sha256sum < "$root/requirements.lock" | cut -d' ' -f1) bytecode"
package="$(cat "$root/setup.py" "$root/setup.cfg" | sha256sum | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$venv/.lock-installed" 2>/dev/null)" != "$lock" ]; then
  if ! "$python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
    echo "scripts/venv.sh: error: $python is not Python 3.11, which the pinned ROS 2 wheels need: set PYTHON to a python3.11" >&2
    exit 2
  fi
  echo "setting up $venv from requirements.lock (once) ..." >&2
  rm -rf "$venv"
  # uv installs the lock in some 15 s where pip takes 2-3 min; pip does it where uv cannot be had. Byte-compiled,
  # as pip does by default and uv only when asked: where PYTHONDONTWRITEBYTECODE is set, every process would
  # otherwise compile each module it imports, every time (a node's start took twice as long, matplotlib's
  # import 2 s).
  uv="$(uv_of "$python" || true)"
  if [ -n "$uv" ] && "$uv" venv -q --python "$python" "$venv" \
      && VIRTUAL_ENV="$venv" "$uv" pip sync -q --compile-bytecode "$root/requirements.lock"; then
    :
  else
    [ -z "$uv" ] || echo "scripts/venv.sh: uv could not install the lock: pip installs it" >&2
    rm -rf "$venv"
    "$python" -m venv "$venv"
    "${pip[@]}" -r "$root/requirements.lock"
  fi
  echo "$lock" > "$venv/.lock-installed"
fi
if [ "$(cat "$venv/.package-installed" 2>/dev/null)" != "$package" ]; then
  "${pip[@]}" --no-deps --no-build-isolation -e "$root"
  echo "$package" > "$venv/.package-installed"
fi
# The package byte-compiled (Python then only checks each module's time stamp): where PYTHONDONTWRITEBYTECODE
# is set, every node process would compile its ~90 modules again, 0.3 s of each start.
"$venv/bin/python" -m compileall -q "$root/scara_cpa_ros" >/dev/null || true  # only a speed-up: never fatal
