# Helpers of the grasp integration tests (sourced).
out=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$out"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$out"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done
  exit 1
}
# field NAME < json: the last numeric value of "NAME":<number> in the input
field() { sed -n "s/.*\"$1\":\(-\{0,1\}[0-9.eE+-]*\).*/\1/p" | tail -1; }
# counter NAME < json (Diagnostics counters: {"name":"NAME","value":N})
counter() { sed -n "s/.*{\"name\":\"$1\",\"value\":\([0-9]*\)}.*/\1/p" | tail -1; }
# check 'awk expression with $1' value
check() { awk -v x="$2" "BEGIN { exit !($1) }"; }
state() { "$bin/tactile-echo" "$1" --json --once -w 10 2>>"$out/echo.log"; }
pub() { "$bin/tactile-pub" "$@" --once -w 10 >>"$out/pub.log" 2>&1 || fail "tactile pub $*"; }
# wait_for TOPIC REGEX SECONDS: until a message on TOPIC matches
wait_for() {
  local end=$((SECONDS + $3))
  while [ $SECONDS -lt $end ]; do
    state "$1" | grep -Eq "$2" && return 0
    sleep 0.2
  done
  return 1
}
