#!/usr/bin/env bash
# Every tactile program (services, tools, the dispatcher): `--help` prints a help text on stdout and exits 0;
# an unknown option exits 2 (a usage error, never CLI11's own codes such as 105/109) with a message on stderr.
set -u
bin="$1"
# These must exist in every build (tactile-train and tactile-eval only with libtorch).
required=(tactile tactile-camera tactile-displacement tactile-classifier tactile-predictor tactile-gripper
  tactile-orchestrator tactile-topics tactile-echo tactile-hz tactile-pub tactile-record tactile-replay
  tactile-info tactile-mcap tactile-launch tactile-sim tactile-dataset tactile-label tactile-track tactile-grasp)
fails=0
for p in "${required[@]}"; do
  [ -x "$bin/$p" ] || { echo "FAIL: $p is not built in $bin"; fails=$((fails + 1)); }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
for exe in "$bin"/tactile*; do
  p=$(basename "$exe")
  case "$p" in tactile-bench-*) continue ;; esac
  [ -x "$exe" ] || continue
  n=$((n + 1))
  timeout 20 "$exe" --help > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ $rc -ne 0 ]; then echo "FAIL: $p --help exited $rc: $(head -c 300 "$tmp/err")"; fails=$((fails + 1)); fi
  if [ "$(wc -c < "$tmp/out")" -lt 80 ]; then
    echo "FAIL: $p --help printed $(wc -c < "$tmp/out") bytes on stdout"; fails=$((fails + 1))
  fi
  timeout 20 "$exe" --no-such-option-xyz > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL: $p --no-such-option-xyz exited $rc (expected 2)"; fails=$((fails + 1)); fi
  if ! grep -qiE "no-such-option-xyz|extraneous|not expected|unknown|error|required" "$tmp/err"; then
    echo "FAIL: $p --no-such-option-xyz said nothing useful on stderr: $(head -c 300 "$tmp/err")"
    fails=$((fails + 1))
  fi
done
echo "$n programs checked, $fails failures"
[ $fails -eq 0 ] && [ $n -ge ${#required[@]} ] && echo PASS
