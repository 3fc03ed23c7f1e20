#!/usr/bin/env bash
# tactile-grasp without --in-process starts tactile-gripper and tactile-orchestrator, drives one contact trial
# per mode and the weights trials over DDS (Command, GripperState, OrchestratorState), and reports them.
set -u
bin="$1"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; [ -f "$out/r/report.md" ] && cat "$out/r/report.md"; tail -20 "$out/log"; exit 1; }
"$bin/tactile-grasp" all --trials 1 --objects bottle --max-weights 2 -o "$out/r" > "$out/log" 2>&1 ||
  fail "tactile-grasp exited $?"
r="$out/r/report.md"
grep -q "STAND-IN" "$r" || fail "a ground-truth run without the stand-in banner"
grep -Eq '^\| With \(closed loop\) \| 1 \|' "$r" || fail "the closed loop did not lift the bottle"
grep -Eq '^\| none \| [0-9]+ of [0-9]+ \|' "$r" || fail "no weights row for reaction none"
grep -Eq '^\| predicted \| 2 of 2 \| no \|' "$r" || fail "predicted slip reaction did not hold both weights"
ls "$out/r/logs"/tactile-orchestrator-*.log > /dev/null 2>&1 || fail "no process logs"
echo PASS
