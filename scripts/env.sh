# Source this file (bash or zsh): `source scripts/env.sh`.
# Gives a shell where roslaunch, rosrun, rostest and roscore find every package of this
# workspace (used from source; no catkin build needed) and run its nodes with the venv's
# interpreter. Networking stays on this machine unless ROS_HOSTNAME or ROS_IP is already set.
if [ -n "${BASH_SOURCE[0]:-}" ]; then _omni_here="${BASH_SOURCE[0]}"; else _omni_here="${(%):-%x}"; fi
OMNI_WS="$(cd "$(dirname "$_omni_here")/.." && pwd)"
export OMNI_WS
unset _omni_here
case ":${ROS_PACKAGE_PATH:-}:" in
  *":$OMNI_WS:"*) ;;
  *) export ROS_PACKAGE_PATH="$OMNI_WS${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}" ;;
esac
case ":$PATH:" in
  *":$OMNI_WS/.venv/bin:"*) ;;
  *) export PATH="$OMNI_WS/.venv/bin:$PATH" ;;
esac
# Every python gets the workspace's packages and the venv's pinned PyPI packages, not only the
# venv's interpreter: rostest puts a `python` linked to /usr/bin/python3 first on PATH (so that
# `#!/usr/bin/env python` nodes run on the Python rostest runs on), and Debian's tools
# (rostopic echo, rosmsg md5) run on /usr/bin/python3 too. The list is the one `make setup`
# registers in the venv (omni_workspace.pth: every package's src/, the generated message and
# dynamic_reconfigure classes), then the venv's site-packages; before setup, the message classes.
_omni_pp="$OMNI_WS/.venv/gen"
_omni_site="$(find "$OMNI_WS/.venv/lib" -mindepth 2 -maxdepth 2 -name site-packages 2>/dev/null \
  | head -n 1)"
if [ -n "$_omni_site" ] && [ -f "$_omni_site/omni_workspace.pth" ]; then
  _omni_pp="$(tr '\n' ':' < "$_omni_site/omni_workspace.pth")$_omni_site"
fi
_omni_new=""
while IFS= read -r _omni_dir; do
  case ":${PYTHONPATH:-}:" in
    *":$_omni_dir:"*) ;;
    *) _omni_new="${_omni_new:+$_omni_new:}$_omni_dir" ;;
  esac
done <<EOF_OMNI_PP
$(echo "$_omni_pp" | tr ':' '\n')
EOF_OMNI_PP
if [ -n "$_omni_new" ]; then export PYTHONPATH="$_omni_new${PYTHONPATH:+:$PYTHONPATH}"; fi
unset _omni_pp _omni_site _omni_new _omni_dir
# One BLAS thread per process, as every node launcher sets (omni_common.one_blas_thread): the
# tests' and benches' own processes run beside the nodes on the same two cores.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
export ROS_PYTHON_VERSION=3
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
if [ -z "${ROS_HOSTNAME:-}" ] && [ -z "${ROS_IP:-}" ]; then
  export ROS_HOSTNAME=localhost
fi
