#!/usr/bin/env bash
# tactile-orchestrator --auto-start waits for live perception: it stays idle (saying what it waits for) while no
# classifier reports, or while one sensor's does not say noncontact, and starts the grasp once every sensor's
# latest event is noncontact and fresh.
set -u
bin="$1"
. "$(dirname "$0")/common.sh"
noncontact='probabilities: [0, 0, 0, 0, 1, 0, 0]'
"$bin/tactile-gripper" --object bottle > "$out/gripper.log" 2>&1 & pids+=($!)
"$bin/tactile-orchestrator" --sensors left,right --auto-start > "$out/orchestrator.log" 2>&1 & pids+=($!)
state gripper/state > /dev/null || fail "no gripper/state"
wait_for orchestrator/state '"reason":"waiting for noncontact events.*left, right' 10 ||
  fail "orchestrator/state does not say it waits for both sensors: $(state orchestrator/state)"
# Only the left classifier runs: still waiting, for the right one.
"$bin/tactile-pub" tactile/left/events tactile_msgs/msg/ContactEvent \
  "{sensor: left, class_id: 4, class_name: noncontact, $noncontact}" -r 10 > "$out/pub_left.log" 2>&1 & pids+=($!)
# The right one reports contact (the gel is not untouched): still waiting.
"$bin/tactile-pub" tactile/right/events tactile_msgs/msg/ContactEvent \
  '{sensor: right, class_id: 3, class_name: stable, probabilities: [0, 0, 0, 1, 0, 0, 0]}' -r 10 \
  > "$out/pub_right.log" 2>&1 & right=$!; pids+=($right)
wait_for orchestrator/state '"reason":"waiting for noncontact events[^"]*of right \(says stable\)"' 10 ||
  fail "not waiting for the right sensor's noncontact: $(state orchestrator/state)"
sleep 1
s=$(state orchestrator/state); echo "$s" | grep -q '"phase_name":"idle' || fail "started without perception: $s"
# A malformed event (class id out of range) is dropped with a warning, not a crash.
pub tactile/right/events tactile_msgs/msg/ContactEvent '{sensor: right, class_id: 9, probabilities: [1, 0, 0, 0, 0, 0, 0]}'
kill $right; wait $right 2>/dev/null
"$bin/tactile-pub" tactile/right/events tactile_msgs/msg/ContactEvent \
  "{sensor: right, class_id: 4, class_name: noncontact, $noncontact}" -r 10 > "$out/pub_right2.log" 2>&1 & pids+=($!)
wait_for orchestrator/state '"phase_name":"(pre_open|closing)' 10 ||
  fail "did not start once both sensors said noncontact: $(state orchestrator/state)"
grep -q "class_id 9 is not a contact event" "$out/orchestrator.log" || fail "the malformed event was not reported"
kill -0 "${pids[1]}" || fail "the orchestrator died"
echo "PASS"
