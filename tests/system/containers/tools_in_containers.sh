# Each process in its own container on a private network: a Fast DDS publisher and a Cyclone publisher in two
# containers, the tools in a third see, echo and time both.
set -u
bin="$1"; src="$2"
fail() { echo "FAIL: $*"; exit 1; }
fast="-e FASTRTPS_DEFAULT_PROFILES_FILE=$src/deploy/fastdds/udp-only.xml"
container fastpub $fast -- "$bin/tactile" pub box/left/events tactile_msgs/msg/ContactEvent \
  "{sensor: left, class_id: 0, class_name: translational_slip, probabilities: [1,0,0,0,0,0,0]}" --vendor fastdds -r 20
container cycpub -- "$bin/tactile" pub box/right/events tactile_msgs/msg/ContactEvent \
  "{sensor: right, class_id: 6, class_name: breaking_contact, probabilities: [0,0,0,0,0,0,1]}" -r 20
out=$(container_run -- "$bin/tactile" topics -v --wait 3); echo "$out"
echo "$out" | grep -q "^/box/left/events \[tactile_msgs/msg/ContactEvent\] 1 publisher" || fail "Fast DDS container not seen"
echo "$out" | grep -q "^/box/right/events \[tactile_msgs/msg/ContactEvent\] 1 publisher" || fail "Cyclone container not seen"
container_run -- "$bin/tactile" echo box/left/events --once --json | grep -q '"class_name":"translational_slip"' || fail "echo Fast DDS container"
container_run -- "$bin/tactile" echo box/right/events --once --json | grep -q '"class_name":"breaking_contact"' || fail "echo Cyclone container"
container_run -- "$bin/tactile" hz box/left/events -n 1 | grep -q "average rate" || fail "hz across containers"
echo PASS
