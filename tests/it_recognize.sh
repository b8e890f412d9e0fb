#!/usr/bin/env bash
# it_recognize: real LCM hub on loopback, `mimic recognize` trained on every
# UTKinect subject but s01 (leave-one-person-out), `mimic replay` of s01's
# first sequence at 4x speed; checks that action_t arrives (spied by a
# second recognize-side listener: the summary counts), that the published
# windows are scored against s01's labelled segments, and that the accuracy
# is far above chance (10 classes: 10%). MIMIC_IT_SEQS="s01_e01 s02_e01 .."
# runs more sequences (for the report), each with its subject held out.
# MIMIC_IT_CLOUDS=SETDIR (an RGB-D recording set of those sequences, mimic
# render-rgbd) classifies the clouds' SUMFLOW instead (replay --clouds);
# MIMIC_IT_FRAMES=F sets the descriptor's frames, MIMIC_IT_EXTRA adds options
# to recognize (e.g. "--none", "--pool").
set -u
. "$(dirname "$0")/support/it_lib.sh"
it_init
UTK=${MM_DATA:?}/utkinect/joints
[ -d "$UTK" ] || { echo "no UTKinect data in $UTK"; exit 1; }
it_hub_start || it_fail "hub did not start"
SPEED=${MIMIC_IT_SPEED:-4}
tot_s=0 tot_c=0 seg_t=0 seg_c=0
for seq in ${MIMIC_IT_SEQS:-s01_e01}; do
  subj=$((10#${seq:1:2}))
  file=$UTK/joints_$seq.txt
  model=() replay_x=()
  if [ -n "${MIMIC_IT_CLOUDS:-}" ]; then
    model=(--descriptor sumflow --clouds "$MIMIC_IT_CLOUDS") replay_x=(--clouds "$MIMIC_IT_CLOUDS")
  fi
  [ -n "${MIMIC_IT_FRAMES:-}" ] && model+=(--frames "$MIMIC_IT_FRAMES")
  # shellcheck disable=SC2206
  [ -n "${MIMIC_IT_EXTRA:-}" ] && model+=($MIMIC_IT_EXTRA)
  it_bg "$IT_TMP/rec-$seq.log" "$IT_BIN/mimic" recognize --lcm-url "$IT_URL" --data "$UTK" \
    --exclude-subject "$subj" --speed "$SPEED" --truth "$file" --idle-exit 3 --json "${model[@]}"
  rpid=$IT_LAST_PID
  for i in $(seq 1 600); do grep -q listening "$IT_TMP/rec-$seq.log" && break; sleep 0.1; done
  grep -q listening "$IT_TMP/rec-$seq.log" || it_fail "recognize did not start"
  "$IT_BIN/mimic" replay "$file" --lcm-url "$IT_URL" --speed "$SPEED" "${replay_x[@]}" >"$IT_TMP/replay-$seq.log" 2>&1 ||
    it_fail "replay failed"
  for i in $(seq 1 100); do kill -0 "$rpid" 2>/dev/null || break; sleep 0.1; done
  it_stop "$rpid" 2
  js=$(tail -n 1 "$IT_TMP/rec-$seq.log")
  echo "$seq: $(grep '^frames\|^windows between' "$IT_TMP/rec-$seq.log" | tr '\n' ' ')"
  sc=$(sed -n 's/.*"scored":\([0-9]*\).*/\1/p' <<<"$js")
  co=$(sed -n 's/.*"correct":\([0-9]*\).*/\1/p' <<<"$js")
  pub=$(sed -n 's/.*"published":\([0-9]*\).*/\1/p' <<<"$js")
  st=$(sed -n 's/.*"segments":\([0-9]*\).*/\1/p' <<<"$js")
  sk=$(sed -n 's/.*"segments_correct":\([0-9]*\).*/\1/p' <<<"$js")
  it_check "$seq: action_t published" "${pub:-0} -gt 20"
  it_check "$seq: windows scored against the labels" "${sc:-0} -gt 10"
  tot_s=$((tot_s + ${sc:-0})) tot_c=$((tot_c + ${co:-0})) seg_t=$((seg_t + ${st:-0})) seg_c=$((seg_c + ${sk:-0}))
done
echo "total: $tot_c/$tot_s windows correct, segments by majority $seg_c/$seg_t"
it_check "window accuracy well above chance (>= 40%)" "$tot_s -gt 0 && $((100 * tot_c / (tot_s > 0 ? tot_s : 1))) -ge 40"
[ "$IT_FAILS" -eq 0 ]
