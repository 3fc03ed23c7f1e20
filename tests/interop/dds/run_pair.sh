#!/usr/bin/env bash
# run_pair.sh SUB_PROGRAM PUB_PROGRAM TYPE TOPIC: starts the subscriber, then the publisher; passes if both do.
set -u
sub="$1"; pub="$2"; type="$3"; topic="$4"
"$sub" sub --type "$type" --topic "$topic" --count 5 --seed 7 --timeout 30 & sub_pid=$!
"$pub" pub --type "$type" --topic "$topic" --count 5 --seed 7 --timeout 30 & pub_pid=$!
wait $sub_pid; sub_rc=$?
wait $pub_pid; pub_rc=$?
echo "subscriber exit $sub_rc, publisher exit $pub_rc"
[ $sub_rc -eq 0 ] && [ $pub_rc -eq 0 ]
