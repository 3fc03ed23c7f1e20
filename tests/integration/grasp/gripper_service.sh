#!/usr/bin/env bash
# tactile-gripper (simulated) executes gripper/command, lifts on an arm command, publishes gripper/state and each
# finger's contact_state, drops invalid commands, and loses the object under a heavy weight.
set -u
bin="$1"
. "$(dirname "$0")/common.sh"
"$bin/tactile-gripper" --object bottle > "$out/gripper.log" 2>&1 & pids+=($!)

s=$(state gripper/state) || fail "no gripper/state"
o=$(echo "$s" | field opening_m)
check 'x > 0.0845 && x < 0.0855' "$o" || fail "initial opening $o m, expected 0.085"
echo "$s" | grep -q '"name":"robotiq_2f85_sim"' || fail "gripper name: $s"

# The bottle is 32 mm wide: closing to 28 mm compresses it (and both gel pads) by 4 mm.
pub gripper/command tactile_msgs/msg/GripperCommand '{mode: 0, opening_m: 0.028, speed_mps: 0.1, force_n: 60, source: test}'
sleep 1.5
s=$(state gripper/state)
o=$(echo "$s" | field opening_m); f=$(echo "$s" | field force_n)
check 'x > 0.0275 && x < 0.0285' "$o" || fail "opening $o m after the command, expected 0.028: $s"
check 'x > 10 && x < 20' "$f" || fail "grip force $f N, expected about 15.5 N: $s"
echo "$s" | grep -q '"status":3' || fail "status is not AT_TARGET(3): $s"
for sensor in left right; do
  c=$(state tactile/$sensor/contact_state) || fail "no contact_state for $sensor"
  echo "$c" | grep -q '"in_contact":true' || fail "$sensor not in contact: $c"
  echo "$c" | grep -q '"object_name":"bottle"' || fail "$sensor object: $c"
  n=$(echo "$c" | field normal_force_n)
  check 'x > 10' "$n" || fail "$sensor normal force $n"
done

# An invalid command (speed 0) is dropped: the gripper stays where it is.
pub gripper/command tactile_msgs/msg/GripperCommand '{mode: 0, opening_m: 0.080, speed_mps: 0.0, force_n: 60}'
sleep 0.8
o=$(state gripper/state | field opening_m)
check 'x > 0.0275 && x < 0.0285' "$o" || fail "an invalid command moved the gripper to $o"

# The arm lifts the object ...
pub command tactile_msgs/msg/Command '{target: arm, verb: lift, argument: "50"}'
sleep 2.5
s=$(state gripper/state); l=$(echo "$s" | field object_lift_m)
check 'x > 0.048 && x < 0.052' "$l" || fail "object lift $l m, expected 0.05: $s"
c=$(state tactile/left/contact_state); q=$(echo "$c" | field shear_y_n)
check 'x > 1.3 && x < 1.7' "$q" || fail "left shear $q N, expected m g / 2 = 1.47 N: $c"
# ... and a 2 kg weight pulls it out of the grip.
pub command tactile_msgs/msg/Command '{target: scenario, verb: add_weight, argument: "2.0"}'
wait_for gripper/state '"message":"object dropped"' 5 || fail "the object was not dropped under 2 kg"
l=$(state gripper/state | field object_lift_m)
check 'x == 0' "$l" || fail "dropped object still at $l m"
# A scenario reset puts a new object between open fingers.
pub command tactile_msgs/msg/Command '{target: scenario, verb: reset, argument: "ball"}'
wait_for tactile/left/contact_state '"object_name":"plastic_ball"' 5 || fail "reset to ball did not take"
echo "PASS"
