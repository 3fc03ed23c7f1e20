#!/usr/bin/env bash
# Image loss between the project's Fast DDS image writer and readers, side by side with a Cyclone reader of the
# same writer (docs/dds.md, "Image loss"). Run by hand as root, from the repository root:
#   tests/bench/dds/image_loss.sh [VARIANT ...]
# VARIANT is BIN_DIR[|PUB_OPTIONS[|SUB_OPTIONS]] (default: build-dds/bin), options of its image-stream pub and
# sub, e.g. 'build-dds/bin|--shm-segment default|--delivery listener' for the layer as it was. Several variants
# run one after the other in every round, so they are compared under the same load.
# Per variant: one publisher of SENSORS x COUNT 640x480 bgr8 frames at 30 Hz (tactile::dds, the camera's writer
# QoS), one tactile::dds reader process serving every sensor (like tactile-displacement) and one Cyclone reader
# process (like tactile hz), both spending WORK_MS of CPU per frame; what each received, counted per frame index.
# Everything runs inside a private network namespace (tests/tools/isolated) on its own domain.
# Environment: COUNT (300), WORK_MS (3), ROUNDS (1), SENSORS (left,right), ROS_DOMAIN_ID (default 217).
set -u
here=$(cd "$(dirname "$0")" && pwd); root=$(cd "$here/../../.." && pwd)
[ $# -gt 0 ] || set -- "$root/build-dds/bin"
if [ "${IMAGE_LOSS_INNER:-0}" != 1 ]; then
  export IMAGE_LOSS_INNER=1 ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-217}
  exec "$root/tests/tools/isolated" image-loss "$0" "$@"
fi
count=${COUNT:-300}; work=${WORK_MS:-3}; rounds=${ROUNDS:-1}; sensors=${SENSORS:-left,right}
nsens=$(echo "$sensors" | tr ',' '\n' | grep -c .)
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
echo "# $(date -u +%FT%TZ): $nsens sensors x $count frames 640x480 bgr8 at 30 Hz, ${work} ms CPU per frame in each reader"
for r in $(seq 1 "$rounds"); do
  for v in "$@"; do
    IFS='|' read -r bin pubopt subopt <<< "$v"
    rm -f "$out"/ready-*
    # shellcheck disable=SC2086
    "$bin/image-stream" sub --vendor fastdds --sensors "$sensors" --count "$count" --work-ms "$work" $subopt \
        --timeout $((count / 30 + 40)) --min-percent 0 --ready "$out/ready-f" > "$out/f" 2> "$out/f.err" & f=$!
    "$bin/image-stream" sub --vendor cyclone --sensors "$sensors" --count "$count" --work-ms "$work" \
        --timeout $((count / 30 + 40)) --min-percent 0 --ready "$out/ready-c" > "$out/c" 2> "$out/c.err" & c=$!
    # shellcheck disable=SC2086
    "$bin/image-stream" pub --sensors "$sensors" --count "$count" --readers 2 --after "$out/ready-f" \
        --after "$out/ready-c" $pubopt > "$out/p" 2> "$out/p.err"
    wait $f $c
    echo "round $r, load $(cut -d' ' -f1-3 /proc/loadavg), $bin ${pubopt:+pub $pubopt }${subopt:+sub $subopt}:"
    sed 's/^/  /' "$out/f" "$out/c"
    [ -s "$out/p.err" ] && sed 's/^/  pub: /' "$out/p.err"
  done
done
