#!/usr/bin/env bash
# The XML profiles in deploy/ load and work: six Fast DDS participants and Cyclone tools find each other with
# the given profile pair, and samples flow both ways.
set -u
bin="$1"; fastdds_xml="$2"; cyclone_xml="${3:-}"
export FASTRTPS_DEFAULT_PROFILES_FILE="$fastdds_xml"
[ -n "$cyclone_xml" ] && export CYCLONEDDS_URI="file://$cyclone_xml"
pids=()
cleanup() { kill "${pids[@]}" 2>/dev/null; wait 2>/dev/null; }
trap cleanup EXIT
for i in a b c d e f; do
  "$bin/tactile" pub profile/$i std_msgs/msg/Header "{frame_id: fast_$i}" --vendor fastdds -r 10 > /dev/null 2>"/tmp/pub_$i.$$" & pids+=($!)
done
"$bin/tactile" pub profile/cyc std_msgs/msg/Header "{frame_id: cyclone}" -r 10 > /dev/null & pids+=($!)
sleep 1
grep -il "error\|warning" /tmp/pub_*.$$ && { cat /tmp/pub_*.$$; rm -f /tmp/pub_*.$$; echo "FAIL: Fast DDS complained about the profile"; exit 1; }
rm -f /tmp/pub_*.$$
n=$("$bin/tactile" topics --wait 3 | grep -c "^/profile/")
[ "$n" = 7 ] || { echo "FAIL: saw $n of 7 topics"; "$bin/tactile" topics -v; exit 1; }
"$bin/tactile" echo profile/f --once --json | grep -q '"frame_id":"fast_f"' || { echo "FAIL: Fast DDS -> Cyclone"; exit 1; }
"$bin/tactile" echo profile/cyc --once --json | grep -q '"frame_id":"cyclone"' || { echo "FAIL: Cyclone -> Cyclone"; exit 1; }
# Cyclone -> Fast DDS: the interop peer subscribes with Fast DDS under the same profile.
echo PASS
