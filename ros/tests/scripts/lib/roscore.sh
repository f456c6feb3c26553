# Sourced by the ROS shell tests: a private roscore on 127.0.0.1 at a free port, with ROS_HOME,
# logs and the parameter server inside $WORK, and cleanup of everything the test started.
# Needs: $WORK (a temporary directory). Defines: start_roscore, start_bg NAME CMD…, stop_all,
# wait_for_service NAME TIMEOUT_S, call_trigger SERVICE → prints the response's message,
# first_sensor_yaml DATASET.yaml OUT.yaml, wait_for_applied SENSOR N [TIMEOUT_S] → sets $stats.

ros_skip_unless_available() {
  local node="$1"
  [ -x "$node" ] || { echo "skipped: $node not built (needs ROS 1: scripts/setup.sh; and -DSONARMAP_BUILD_ROS_NODE=ON, the default)"; exit 77; }
  for tool in roscore rosparam rosservice rosbag; do
    command -v "$tool" >/dev/null || { echo "skipped: $tool not on PATH (install ROS 1: scripts/setup.sh)"; exit 77; }
  done
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

BG_PIDS=()
start_bg() {  # start_bg NAME CMD… : runs in the background, output in $WORK/NAME.log
  local name="$1"; shift
  "$@" >"$WORK/$name.log" 2>&1 &
  BG_PIDS+=($!)
  eval "PID_$name=$!"
}

stop_all() {
  local i
  for ((i = ${#BG_PIDS[@]} - 1; i >= 0; i--)); do
    kill -INT "${BG_PIDS[i]}" 2>/dev/null || true
  done
  for ((i = ${#BG_PIDS[@]} - 1; i >= 0; i--)); do
    for _ in $(seq 50); do kill -0 "${BG_PIDS[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${BG_PIDS[i]}" 2>/dev/null || true
  done
  BG_PIDS=()
}

start_roscore() {
  export ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
  export ROS_HOME="$WORK/ros_home" ROS_LOG_DIR="$WORK/ros_log"
  local port
  for _ in 1 2 3; do
    port="$(free_port)"
    export ROS_MASTER_URI="http://127.0.0.1:$port"
    start_bg roscore roscore -p "$port"
    for _ in $(seq 100); do
      if rosparam get /run_id >/dev/null 2>&1; then echo "roscore on $ROS_MASTER_URI"; return 0; fi
      kill -0 "$PID_roscore" 2>/dev/null || break
      sleep 0.2
    done
    stop_all
  done
  echo "FAIL: roscore did not start: $(tail -5 "$WORK/roscore.log")" >&2
  exit 1
}

wait_for_service() {  # wait_for_service NAME TIMEOUT_S
  local deadline=$((SECONDS + $2))
  while ((SECONDS < deadline)); do
    rosservice list 2>/dev/null | grep -qx "$1" && return 0
    sleep 0.3
  done
  echo "FAIL: service $1 did not appear within $2 s" >&2
  return 1
}

call_trigger() {  # the `message` of a std_srvs/Trigger response, as plain text
  rosservice call "$1" | python3 -c 'import sys, yaml; r = yaml.safe_load(sys.stdin); print(r["message"]); sys.exit(0 if r["success"] else 1)'
}

first_sensor_yaml() {  # first_sensor_yaml DATASET.yaml OUT.yaml : the dataset's first sensor as a sonar file
  python3 - "$1" "$2" <<'PY'
import sys, yaml
yaml.safe_dump(yaml.safe_load(open(sys.argv[1]))["sensors"][0], open(sys.argv[2], "w"))
PY
}

wait_for_applied() {  # wait_for_applied SENSOR N [TIMEOUT_S=120] : polls ~stats until SENSOR applied N frames.
  # Sets $stats (the last ~stats JSON) and $applied; returns 1 if the count was not reached in time.
  local deadline=$((SECONDS + ${3:-120}))
  applied=0
  while ((SECONDS < deadline)); do
    stats="$(call_trigger /sonarmap_node/stats)" || return 1
    applied="$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["sensors"][sys.argv[2]]["applied"])' "$stats" "$1")"
    [ "$applied" -ge "$2" ] && break
    sleep 0.2
  done
  [ "$applied" -eq "$2" ]
}
