#!/usr/bin/env bash
# tactile-orchestrator closes the simulated gripper until a "making_contact" event (published with tactile pub),
# squeezes, lifts, and tightens when a slip event arrives.
set -u
bin="$1"
. "$(dirname "$0")/common.sh"
"$bin/tactile-gripper" --object bottle > "$out/gripper.log" 2>&1 & pids+=($!)
"$bin/tactile-orchestrator" --sensors left,right --reaction detected --close-timeout 60 --lift-time 1.5 \
  --hold-time 0 > "$out/orchestrator.log" 2>&1 & pids+=($!)
state gripper/state > /dev/null || fail "no gripper/state"
wait_for orchestrator/state '"phase_name":"idle' 10 || fail "orchestrator/state not idle"
# Two processes read `command`: tactile pub may see the gripper's reader before the orchestrator's, so retry.
started=0
for attempt in 1 2 3; do
  pub command tactile_msgs/msg/Command '{target: orchestrator, verb: grasp}'
  if wait_for orchestrator/state '"phase_name":"(pre_open|closing)' 4; then started=1; break; fi
done
[ $started = 1 ] || fail "the orchestrator did not start the grasp"
wait_for orchestrator/state '"phase_name":"closing' 10 || fail "the orchestrator did not start closing"
# Until an event says so, the gripper closes onto the bottle (32 mm) and stalls at its 20 N closing limit.
sleep 3.5
s=$(state orchestrator/state); echo "$s" | grep -q '"phase_name":"closing' || fail "left CLOSING without an event: $s"
o=$(state gripper/state | field opening_m)
check 'x < 0.0320' "$o" || fail "gripper at $o m: not closed onto the object"
pub tactile/left/events tactile_msgs/msg/ContactEvent \
  '{sensor: left, class_id: 5, class_name: making_contact, probabilities: [0, 0, 0, 0, 0, 1, 0]}'
wait_for orchestrator/state '"phase_name":"(squeezing|lifting|holding)' 5 || fail "making_contact did not end CLOSING"
c=$(state orchestrator/state)
contact=$(echo "$c" | field contact_opening_m); target=$(echo "$c" | field target_opening_m)
[ -n "$contact" ] && [ -n "$target" ] || fail "no openings in orchestrator/state: $c"
check 'x > 0.00095 && x < 0.00105' "$(awk -v a="$contact" -v b="$target" 'BEGIN { print a - b }')" ||
  fail "squeeze target $target m is not 1 mm inside the contact opening $contact m"
wait_for orchestrator/state '"phase_name":"holding' 10 || fail "never reached HOLDING"
# The arm (60 mm/s, 400 mm/s^2) needs ~1.8 s for the 100 mm lift, longer than the 1.5 s lift time given above:
# HOLDING may begin while the arm still rises, so wait for the lift rather than sample it once.
lifted=0
for i in $(seq 1 25); do
  l=$(state gripper/state | field object_lift_m)
  if check 'x > 0.09' "$l"; then lifted=1; break; fi
  sleep 0.2
done
[ $lifted = 1 ] || fail "object lift $l m after the lift"
t0=$(state orchestrator/state | field tightenings)
[ "$t0" = "0" ] || fail "tightened before any slip: $t0"
f0=$(state orchestrator/state | field force_limit_n)
pub tactile/right/events tactile_msgs/msg/ContactEvent \
  '{sensor: right, class_id: 0, class_name: translational_slip, probabilities: [0.9, 0.02, 0.02, 0.02, 0.02, 0.01, 0.01]}'
wait_for orchestrator/state '"tightenings":1[,}]' 5 || fail "slip did not tighten"
c=$(state orchestrator/state)
t1=$(echo "$c" | field target_opening_m); f1=$(echo "$c" | field force_limit_n)
check "x < $target" "$t1" || fail "tightening did not close further: $t1 m vs $target m"
check "x > $f0" "$f1" || fail "tightening did not raise the force limit: $f1 N vs $f0 N"
# The gripper follows the tighter command.
sleep 1
g=$(state gripper/state | field target_opening_m)
check "x < $target" "$g" || fail "gripper target $g m not below $target m"
# A low-confidence slip is ignored.
pub tactile/right/events tactile_msgs/msg/ContactEvent \
  '{sensor: right, class_id: 0, class_name: translational_slip, probabilities: [0.3, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1]}'
sleep 1
state orchestrator/state | grep -Eq '"tightenings":1[,}]' || fail "a low-confidence slip tightened"
echo "PASS"
