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
# The message classes generated at set-up (smach_msgs), for the tools that run on Debian's
# /usr/bin/python3 rather than the venv (rostopic echo, rosmsg md5).
case ":${PYTHONPATH:-}:" in
  *":$OMNI_WS/.venv/gen:"*) ;;
  *) export PYTHONPATH="$OMNI_WS/.venv/gen${PYTHONPATH:+:$PYTHONPATH}" ;;
esac
export ROS_PYTHON_VERSION=3
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
if [ -z "${ROS_HOSTNAME:-}" ] && [ -z "${ROS_IP:-}" ]; then
  export ROS_HOSTNAME=localhost
fi
