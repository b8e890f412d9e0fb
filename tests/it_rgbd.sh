#!/usr/bin/env bash
# it_rgbd: RGB-D recordings end to end, all real parts (OSMesa, the files,
# an LCM hub on loopback):
# 1. `mimic render-rgbd` renders two UTKinect subjects' sequences (s01_e02,
#    s02_e02, cut to their first walk/sitDown/standUp) at 30 fps into a
#    recording set; the lists, indexes and PCD frames are complete and no
#    temporary file is left;
# 2. `mimic recognize-eval --descriptor sumflow --clouds` reads the
#    recordings, computes the flow (2 jobs), caches it, and a second run from
#    the cache gives the same JSON; a broken index is named by file:line;
# 3. live: `mimic replay --clouds` publishes the skeleton and the clouds of
#    s01_e02, `mimic recognize --descriptor sumflow` (trained on s02 only)
#    receives every cloud, classifies windows and scores them.
# Under ASan (MM_BUILD=*asan*) the recordings are cut to 7 s (walk only) to
# keep CI short: the same code runs, the accuracy check is skipped.
set -u
. "$(dirname "$0")/support/it_lib.sh"
it_init
UTK=${MM_DATA:?}/utkinect/joints
[ -d "$UTK" ] || it_fail "no UTKinect data in $UTK"
SECS=23.5 ASAN=0
if [[ "${MM_BUILD:-build}" == *asan* ]]; then SECS=7 ASAN=1; fi
SET=$IT_TMP/set
out=$("$IT_BIN/mimic" render-rgbd --out "$SET" --data "$UTK" --seq s01_e02,s02_e02 --max-seconds "$SECS" --json \
  2>"$IT_TMP/render.err") || it_fail "render-rgbd failed: $(tail -3 "$IT_TMP/render.err")"
js=$(tail -n 1 <<<"$out")
echo "render: $js"
nf=$(awk -v s="$SECS" 'BEGIN{print 2 * (int(s * 30) + 1)}')
it_check "two recordings rendered" "$(sed -n 's/.*"recordings":\([0-9]*\).*/\1/p' <<<"$js") -eq 2"
it_check "30 fps for ${SECS} s each: $nf frames" "$(sed -n 's/.*"frames":\([0-9]*\).*/\1/p' <<<"$js") -eq $nf"
ppf=$(sed -n 's/.*"points_per_frame":\([0-9]*\).*/\1/p' <<<"$js")
it_check "a person cloud is thousands of 2 cm voxels ($ppf)" "${ppf:-0} -gt 1000 && ${ppf:-0} -lt 8000"
nseg=$(grep -vc '^#' "$SET/segments.txt")
want_seg=$((ASAN ? 2 : 6))
it_check "labelled segments inside the cut: $nseg" "$nseg -eq $want_seg"
it_check "every frame has its PCD" "$(ls "$SET"/s01_e02/*.pcd "$SET"/s02_e02/*.pcd | wc -l) -eq $nf"
it_check "no temporary file left" "$(find "$SET" -name '*.tmp*' | wc -l) -eq 0"

ev() { "$IT_BIN/mimic" recognize-eval --descriptor sumflow --frames 10 --clouds "$1" --jobs 2 --json; }
e1=$(ev "$SET" 2>"$IT_TMP/eval.err" | tail -n 1) || it_fail "recognize-eval failed: $(tail -3 "$IT_TMP/eval.err")"
echo "eval: $e1"
it_check "every segment evaluated" "$(sed -n 's/.*"n_test":\([0-9]*\).*/\1/p' <<<"$e1") -eq $nseg"
it_check "flow cached per recording" "-s $SET/s01_e02/sumflow-r1.f32 && -s $SET/s02_e02/sumflow-r1.f32"
e2=$(ev "$SET" 2>/dev/null | tail -n 1)
it_check "the cached flow gives the same result" "'$e1' == '$e2'"
cp -r "$SET" "$IT_TMP/bad"
sed -i '5s/.*/5 garbage/' "$IT_TMP/bad/s02_e02/index.txt"
ev "$IT_TMP/bad" >/dev/null 2>"$IT_TMP/bad.err"
rc=$?
it_check "a broken index fails (rc $rc) naming file:line" \
  "$rc -eq 1 && \$(grep -c 'bad/s02_e02/index.txt:5:' $IT_TMP/bad.err) -eq 1"

# live: both streams through a hub
awk -v last=$((56 + ${SECS%.*} * 30)) '$1 <= last' "$UTK/joints_s01_e02.txt" >"$IT_TMP/joints_s01_e02.txt"
it_hub_start || it_fail "hub did not start"
SPEED=$((ASAN ? 1 : 2))
it_bg "$IT_TMP/rec.log" "$IT_BIN/mimic" recognize --lcm-url "$IT_URL" --descriptor sumflow --clouds "$SET" \
  --exclude-subject 1 --frames 10 --window 1.5 --hop 0.25 --speed "$SPEED" --truth "$IT_TMP/joints_s01_e02.txt" \
  --labels "$UTK/actionLabel.txt" --idle-exit 3 --json
rpid=$IT_LAST_PID
for i in $(seq 1 300); do grep -q listening "$IT_TMP/rec.log" && break; sleep 0.1; done
grep -q listening "$IT_TMP/rec.log" || it_fail "recognize did not start"
rp=$("$IT_BIN/mimic" replay "$IT_TMP/joints_s01_e02.txt" --labels "$UTK/actionLabel.txt" --clouds "$SET" \
  --lcm-url "$IT_URL" --speed "$SPEED" --json 2>"$IT_TMP/replay.err" | tail -n 1) ||
  it_fail "replay failed: $(tail -3 "$IT_TMP/replay.err")"
echo "replay: $rp"
for i in $(seq 1 200); do kill -0 "$rpid" 2>/dev/null || break; sleep 0.1; done
it_stop "$rpid" 2
rj=$(tail -n 1 "$IT_TMP/rec.log")
echo "recognize: $rj"
sent=$(sed -n 's/.*"clouds_sent":\([0-9]*\).*/\1/p' <<<"$rp")
got=$(sed -n 's/.*"clouds":\([0-9]*\).*/\1/p' <<<"$rj")
it_check "replay sent every recorded cloud ($sent)" "${sent:-0} -eq $((nf / 2))"
it_check "recognize received all of them ($got)" "${got:-0} -eq ${sent:-1}"
it_check "no bad message" "$(sed -n 's/.*"bad":\([0-9]*\).*/\1/p' <<<"$rj") -eq 0"
it_check "SUMFLOW windows published" "$(sed -n 's/.*"published":\([0-9]*\).*/\1/p' <<<"$rj") -gt 10"
sc=$(sed -n 's/.*"scored":\([0-9]*\).*/\1/p' <<<"$rj")
co=$(sed -n 's/.*"correct":\([0-9]*\).*/\1/p' <<<"$rj")
it_check "windows scored against s01_e02's labels ($sc)" "${sc:-0} -gt $((ASAN ? 2 : 5))"
if [ "$ASAN" -eq 0 ]; then
  # 3 classes, trained on one other person only: chance is 33 %
  it_check "live SUMFLOW accuracy above chance ($co/$sc)" "${sc:-0} -gt 0 && $((100 * ${co:-0} / ${sc:-1})) -gt 40"
fi
[ "$IT_FAILS" -eq 0 ]
