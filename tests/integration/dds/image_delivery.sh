#!/usr/bin/env bash
# Camera-sized images reach the project's Fast DDS readers: 2 sensors x 60 640x480 bgr8 frames at 30 Hz from
# one tactile::dds participant (the writer QoS and shared-memory segment tactile-camera uses) to one reader
# process serving both sensors with callbacks on the subscribers' own threads (as tactile-displacement) and
# one with callbacks on Fast DDS's receive thread (the default), each spending 3 ms of CPU per frame.
# Every reader must get >= 95 % of each sensor's frames, counted by frame index. With Fast DDS's default
# 512 KB segment both lost 30-70 % here (docs/dds.md, "Image loss").
set -u
bin="$1"
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
n=60
"$bin/image-stream" sub --vendor fastdds --delivery thread --sensors left,right --count $n --work-ms 3 \
    --timeout 60 --min-percent 95 --ready "$out/ready-t" > "$out/thread" 2>&1 & t=$!
"$bin/image-stream" sub --vendor fastdds --delivery listener --sensors left,right --count $n --work-ms 3 \
    --timeout 60 --min-percent 95 --ready "$out/ready-l" > "$out/listener" 2>&1 & l=$!
"$bin/image-stream" pub --sensors left,right --count $n --rate 30 --readers 2 --wait 40 \
    --after "$out/ready-t" --after "$out/ready-l" > "$out/pub" 2>&1; p=$?
wait $t; trc=$?
wait $l; lrc=$?
echo "publisher:"; cat "$out/pub"
echo "reader, callbacks on own threads:"; cat "$out/thread"
echo "reader, callbacks on the receive thread:"; cat "$out/listener"
[ $p -eq 0 ] || { echo "FAIL: the publisher did not publish (exit $p)"; exit 1; }
grep -q "^published=$((2 * n))$" "$out/pub" || { echo "FAIL: not all $((2 * n)) frames were written"; exit 1; }
[ $trc -eq 0 ] || { echo "FAIL: the reader with own threads got less than 95 % of a sensor's frames"; exit 1; }
[ $lrc -eq 0 ] || { echo "FAIL: the reader with listener callbacks got less than 95 % of a sensor's frames"; exit 1; }
echo PASS
