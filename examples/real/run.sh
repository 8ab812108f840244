#!/usr/bin/env bash
# vmocap on the two real clips of ../shared/data/video (issue #5, "Real video"): runs `vmocap track`
# with the hand-placed keyframes of this folder in all four variants (linear / template-ik, with and
# without the gradient refinement), measures wall time and peak RSS of each run, and builds the
# overlay strips the README shows.
#
# usage: examples/real/run.sh VMOCAP_BINARY OUT_DIR [IMAGES_DIR]
#   OUT_DIR/<clip>/<variant>/{result.json,overlay.mp4,motion.bvh,stderr.txt,time.txt}
#   OUT_DIR/summary.md              one row per run: time, RSS, the pipeline's summary line, residual,
#                                   confidence and suggested keyframes; the first row per clip
#                                   (template-ik_refine_trackonly) is the default track without
#                                   --overlay/--bvh, the figure for the tracker's own time and memory
#   OUT_DIR/real_<clip>.png         the strip of STRIP_VARIANT (default template-ik_refine)
#   OUT_DIR/real_<clip>_3d.png      the same frames from template-ik + refine with --mode 3d
#   OUT_DIR/real_<clip>_variants.png   the same frames for all four variants, one row each
#   OUT_DIR/keys_<clip>_<frame>.png the keyed landmarks drawn on each keyframe (to check placement)
#   IMAGES_DIR (optional, e.g. docs/images): real_<clip>.png and real_<clip>_3d.png copied there
# The clips are not part of the repository: without ../shared/data/video (or $VMOCAP_SHARED_DIR/data/
# video) the script says so and exits 0.
set -euo pipefail

if (($# < 2)); then
  sed -n '2,18p' "$0" >&2
  exit 2
fi
VMOCAP=$(realpath "$1")
OUT=$2
IMAGES=${3:-}
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
VIDEO_DIR=${VMOCAP_SHARED_DIR:-$REPO/../shared}/data/video
STRIP_VARIANT=${STRIP_VARIANT:-template-ik_refine}
FONT=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf

if [[ ! -d $VIDEO_DIR ]]; then
  echo "run.sh: skipping: $VIDEO_DIR not found (the real clips are not in the repository)" >&2
  exit 0
fi
[[ -x $VMOCAP ]] || { echo "run.sh: $1 is not an executable" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "run.sh: ffmpeg not found" >&2; exit 2; }
mkdir -p "$OUT"

# clip name | video | keys | strip frames (not keyframes: those match by construction) | crop W:H:X:Y
CLIPS=(
  "balance|pose2sim_cam01_balance.mp4|pose2sim_balance_keys.json|15 30 55 65 88|1080:1150:0:230"
  "dribble|mmhuman3d_dribble.mp4|mmhuman3d_dribble_keys.json|6 11 17 27 33|1080:1200:0:380"
)
VARIANTS=("template-ik_refine" "template-ik_norefine" "linear_refine" "linear_norefine")
STRIP_TILE_W=320  # five tiles: a 1600 px wide strip

# Runs one track; records time and RSS (GNU time when present, else bash's wall time only). With
# outputs=track_only no overlay and no BVH are written (writing the 1080x1920 H.264 overlay costs
# about 100-200 MB of encoder buffers and several seconds, which is not the tracker's).
run_track() {
  local video=$1 keys=$2 dir=$3 init=$4 refine=$5 outputs=${6:-all} mode=${7:-planar}
  mkdir -p "$dir"
  local args=(track "$video" --keys "$keys" --out "$dir/result.json" --init "$init" --suggest-keyframes)
  [[ $outputs == all ]] && args+=(--overlay "$dir/overlay.mp4" --bvh "$dir/motion.bvh")
  [[ $refine == norefine ]] && args+=(--no-refine)
  [[ $mode == 3d ]] && args+=(--mode 3d)
  echo "run.sh: vmocap ${args[*]}" >&2
  if [[ -x /usr/bin/time ]]; then
    /usr/bin/time -v -o "$dir/time.txt" "$VMOCAP" "${args[@]}" >"$dir/stdout.txt" 2>"$dir/stderr.txt"
  else
    local start=$SECONDS
    "$VMOCAP" "${args[@]}" >"$dir/stdout.txt" 2>"$dir/stderr.txt"
    echo "Elapsed (wall clock) time (h:mm:ss or m:ss): 0:$((SECONDS - start))" >"$dir/time.txt"
  fi
}

# Prints "mean residual | mean confidence (non-key frames) | min confidence" of a result.json.
result_stats() {
  python3 - "$1" <<'EOF' 2>/dev/null || echo "- | - | -"
import json, sys
frames = json.load(open(sys.argv[1]))["frames"]
res = [f["residual"] for f in frames if "residual" in f]
con = [f["confidence"] for f in frames if "confidence" in f and f["confidence"] < 1.0]
fmt = lambda v, digits: ("%%.%df" % digits) % v if v is not None else "-"
print("%s | %s | %s" % (fmt(sum(res) / len(res) if res else None, 2),
                        fmt(sum(con) / len(con) if con else None, 3), fmt(min(con) if con else None, 3)))
EOF
}

# Builds a strip of `frames` from `video` (cropped, labelled with the frame number).
make_strip() {
  local video=$1 frames=$2 crop=$3 out=$4 label=${5:-}
  local select="" f
  for f in $frames; do select+="${select:++}eq(n\\,$f)"; done
  local text=""
  if [[ -f $FONT ]]; then
    # %{n} counts the selected frames, so the labels are written per tile from the list.
    local i=0
    text=",drawtext=fontfile=$FONT:fontsize=44:fontcolor=white:borderw=3:bordercolor=black:x=16:y=12:text='"
    text+="${label}frame %{eif\\:"
    local expr="0" fr
    for fr in $frames; do expr="if(eq(n\\,$i)\\,$fr\\,$expr)"; i=$((i + 1)); done
    text+="$expr\\:d}'"
  fi
  local n
  n=$(wc -w <<<"$frames")
  ffmpeg -v error -y -i "$video" -vf \
    "select='$select',crop=$crop$text,scale=$STRIP_TILE_W:-2,tile=${n}x1" \
    -frames:v 1 -update 1 "$out"
}

{
  echo "| clip | variant | wall s | user CPU s | peak RSS MB | vmocap track summary | mean residual | mean confidence | min confidence | suggested keyframes |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
} >"$OUT/summary.md"

failed=0
for clip in "${CLIPS[@]}"; do
  IFS='|' read -r name video keys frames crop <<<"$clip"
  video=$VIDEO_DIR/$video
  keys=$HERE/$keys
  for k in $(python3 -c "import json,sys; print(' '.join(str(k['frame']) for k in json.load(open(sys.argv[1]))['keyframes']))" "$keys" 2>/dev/null); do
    python3 "$HERE/draw_keys.py" "$keys" "$k" "$video" "$OUT/keys_${name}_$k.png" || true
  done
  for variant in template-ik_refine_trackonly "${VARIANTS[@]}" template-ik_refine_all_3d; do
    dir=$OUT/$name/$variant
    IFS=_ read -r init refine outputs mode <<<"$variant"
    if ! run_track "$video" "$keys" "$dir" "$init" "$refine" "${outputs:-all}" "${mode:-planar}"; then
      # A failed run is reported (its stderr names the cause) and the others still run.
      echo "run.sh: $name $variant failed: $(tail -n 1 "$dir/stderr.txt")" >&2
      echo "| $name | $variant | failed: $(tail -n 1 "$dir/stderr.txt" | tr '|' '/') | | | | | | | |" >>"$OUT/summary.md"
      failed=1
      continue
    fi
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$dir/time.txt" |
      awk -F: '{s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; printf "%.1f", s}')
    user=$(sed -n 's/.*User time (seconds): //p' "$dir/time.txt")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$dir/time.txt" |
      awk '{printf "%.0f", $1 / 1024}')
    summary=$(sed -n 's/^vmocap track: //p' "$dir/stderr.txt")
    suggested=$(sed -n 's/^suggested keyframes: *//p' "$dir/stdout.txt")
    echo "| $name | $variant | $wall | ${user:--} | ${rss:--} | $summary | $(result_stats "$dir/result.json") | ${suggested:--} |" >>"$OUT/summary.md"
  done
  [[ -f $OUT/$name/$STRIP_VARIANT/overlay.mp4 ]] || continue
  make_strip "$OUT/$name/$STRIP_VARIANT/overlay.mp4" "$frames" "$crop" "$OUT/real_$name.png"
  rows=()
  for variant in "${VARIANTS[@]}"; do
    [[ -f $OUT/$name/$variant/overlay.mp4 ]] || continue
    make_strip "$OUT/$name/$variant/overlay.mp4" "$frames" "$crop" "$OUT/$name/$variant/strip.png" "$variant  "
    rows+=(-i "$OUT/$name/$variant/strip.png")
  done
  if ((${#rows[@]} > 2)); then
    ffmpeg -v error -y "${rows[@]}" -filter_complex "vstack=inputs=$((${#rows[@]} / 2))" -update 1 \
      "$OUT/real_${name}_variants.png"
  fi
  if [[ -f $OUT/$name/template-ik_refine_all_3d/overlay.mp4 ]]; then
    make_strip "$OUT/$name/template-ik_refine_all_3d/overlay.mp4" "$frames" "$crop" "$OUT/real_${name}_3d.png"
  fi
  if [[ -n $IMAGES ]]; then
    mkdir -p "$IMAGES"
    cp "$OUT/real_$name.png" "$IMAGES/real_$name.png"
    [[ -f $OUT/real_${name}_3d.png ]] && cp "$OUT/real_${name}_3d.png" "$IMAGES/real_${name}_3d.png"
  fi
done
cat "$OUT/summary.md"
exit "$failed"
