#!/usr/bin/env bash
# tactile topics / echo / hz against a running publisher of each vendor.
set -u
bin="$1"
fail() { echo "FAIL: $*"; exit 1; }
for vendor in fastdds cyclone; do
  "$bin/tactile" pub tactile/left/events tactile_msgs/msg/ContactEvent \
    "{sensor: left, class_id: 1, class_name: rotational_slip, probabilities: [0.05, 0.7, 0.05, 0.05, 0.05, 0.05, 0.05], model_name: lstm-$vendor}" \
    --rate 20 --vendor $vendor > /dev/null & pub=$!
  topics=$("$bin/tactile" topics -v --wait 2)
  echo "$topics"
  echo "$topics" | grep -q "^/tactile/left/events \[tactile_msgs/msg/ContactEvent\] 1 publisher" || fail "$vendor: topics"
  yaml=$("$bin/tactile" echo tactile/left/events --once)
  echo "$yaml"
  echo "$yaml" | grep -q "^class_name: rotational_slip$" || fail "$vendor: echo yaml"
  echo "$yaml" | grep -q "^model_name: lstm-$vendor$" || fail "$vendor: echo yaml model"
  json=$("$bin/tactile" echo /tactile/left/events --count 3 --json)
  [ "$(echo "$json" | grep -c '"class_id":1')" = 3 ] || fail "$vendor: echo --count 3 --json"
  hz=$("$bin/tactile" hz tactile/left/events -n 2)
  echo "$hz"
  echo "$hz" | grep -Eq "average rate: [1-9][0-9]*\.[0-9]+" || fail "$vendor: hz"
  kill $pub; wait $pub 2>/dev/null
done
"$bin/tactile" echo no/such/topic --wait 1 2>&1 | grep -q "no publisher of 'no/such/topic'" || fail "missing topic error"
"$bin/tactile" echo 2>&1 | grep -q "topic is required" || fail "usage error"
"$bin/tactile" nosuchverb 2>&1 | grep -q "not a tactile command" || fail "unknown verb"
"$bin/tactile" hz some/topic --window 1 > /dev/null 2>&1; [ $? = 2 ] || fail "bad option must exit 2"
"$bin/tactile" topics --help | grep -q "List the topics" || fail "help"
ROS_DOMAIN_ID=999 "$bin/tactile" topics > /dev/null 2>&1; [ $? = 2 ] || fail "bad ROS_DOMAIN_ID must exit 2"
echo PASS
