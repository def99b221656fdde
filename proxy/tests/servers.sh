# Shared by the scripts that start servers on loopback (sourced, not run): a scratch folder
# `$work` removed on exit, the servers in `pids` stopped on exit, their logs shown on
# failure, and `listening_url OUT PID`, which waits for a server's first stdout line
# (`... listening on http://HOST:PORT`) and prints the URL.

work="$(mktemp -d)"
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ]; then
    for log in "$work"/*.log "$work"/*.out; do
      [ -s "$log" ] && { echo "--- $log" >&2; tail -n 40 "$log" >&2; }
    done
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT

listening_url() {
  local out="$1" pid="$2"
  for _ in $(seq 1 200); do
    if [ -s "$out" ]; then
      sed -n '1s/.* listening on //p' "$out"
      return 0
    fi
    kill -0 "$pid" 2>/dev/null || { echo "error: a server exited before listening" >&2; return 1; }
    sleep 0.05
  done
  echo "error: a server did not start listening in time" >&2
  return 1
}
