# Three machines on one network segment (tests/tools/multihost): a Fast DDS publisher on host 1, a Cyclone
# publisher on host 2, and the tools on host 3 see both topics, echo both and measure their rate; then the
# unicast-peers profiles (no multicast) are used with the hosts' addresses filled in.
set -u
bin="$1"; src="$2"
fail() { echo "FAIL: $*"; exit 1; }
export FASTRTPS_DEFAULT_PROFILES_FILE="$src/deploy/fastdds/udp-only.xml"
run_on 1 "$bin/tactile" pub lab/left/events tactile_msgs/msg/ContactEvent "{sensor: left, class_id: 3, class_name: stable, probabilities: [0,0,0,1,0,0,0]}" --vendor fastdds -r 15 > /dev/null & p1=$!
run_on 2 "$bin/tactile" pub lab/right/events tactile_msgs/msg/ContactEvent "{sensor: right, class_id: 4, class_name: noncontact, probabilities: [0,0,0,0,1,0,0]}" -r 15 > /dev/null & p2=$!
# run_on's background job is a subshell: stop the programs themselves (patterns unique to this test).
stop_all() { pkill -f 'tactile-pub lab/' 2>/dev/null; pkill -f 'tactile pub lab/' 2>/dev/null; true; }
trap 'stop_all; rm -rf ${tmp:-/nonexistent}' EXIT
out=$(run_on 3 "$bin/tactile" topics -v --wait 3); echo "$out"
echo "$out" | grep -q "^/lab/left/events \[tactile_msgs/msg/ContactEvent\] 1 publisher" || fail "host 3 does not see host 1"
echo "$out" | grep -q "^/lab/right/events \[tactile_msgs/msg/ContactEvent\] 1 publisher" || fail "host 3 does not see host 2"
run_on 3 "$bin/tactile" echo lab/left/events --once --json | grep -q '"sensor":"left"' || fail "echo from host 1"
run_on 3 "$bin/tactile" echo lab/right/events --once --json | grep -q '"sensor":"right"' || fail "echo from host 2"
run_on 3 "$bin/tactile" hz lab/left/events -n 1 | grep -q "average rate" || fail "hz across hosts"
stop_all; wait $p1 $p2 2>/dev/null
# Without multicast: unicast peer lists naming the three hosts.
tmp=$(mktemp -d)
sed "s#192.0.2.11#$SUBNET.1#; s#192.0.2.12#$SUBNET.2#; s#</initialPeersList>#<locator><udpv4><address>$SUBNET.3</address></udpv4></locator></initialPeersList>#" \
  "$src/deploy/fastdds/unicast-peers.xml" > "$tmp/fast.xml"
sed "s#eth0\"/>.*#eth0\"/>#; s#192.0.2.11#$SUBNET.1#; s#192.0.2.12#$SUBNET.2#; s#</Peers>#<Peer address=\"$SUBNET.3\"/></Peers>#" \
  "$src/deploy/cyclonedds/unicast-peers.xml" > "$tmp/cyc.xml"
for i in 1 2 3; do run_on $i ip route del 224.0.0.0/4 dev eth0; done   # no multicast route any more
export FASTRTPS_DEFAULT_PROFILES_FILE="$tmp/fast.xml" CYCLONEDDS_URI="file://$tmp/cyc.xml"
run_on 1 "$bin/tactile" pub lab/uni tactile_msgs/msg/Command "{verb: unicast_ok}" --vendor fastdds -r 10 > /dev/null & p1=$!
run_on 3 "$bin/tactile" echo lab/uni --once --json --wait 15 | grep -q '"verb":"unicast_ok"' || fail "unicast discovery across hosts"
echo PASS
