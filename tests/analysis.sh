# Command-line tests of `vfb analyze` (src/analysis): a synthetic run folder
# end to end, summary.txt merged, the frame options, and bad input (one
# clear line, exit 2, nothing written).
source tests/lib.sh

run="$TMP/run"
expect_exit 0 "make a synthetic lattice run" "$VFB" analyze --make-synthetic "$run" --count 40
printf 'status = ok\nmy_key = 42\n' > "$run/summary.txt"
expect_exit 0 "analyze the run folder" "$VFB" analyze "$run" --segment 20 --no-figure
expect_stdout "correlation (0\.9[5-9][0-9]|1\.000) at 20 frames" "lattice repeats at two periods (stdout)"
for k in d_b_mm sd_d_b_mm u_b_m_s lambda_h_mm lambda_v_mm correlation correlation_1t \
         bubbles_per_frame frames segments r2_compact r2_compact_sd r1_compact r1_compact_sd \
         lattice_index lattice_index_sd compact_fraction structure surface_roughness_mm \
         surface_roughness_mm_sd analysis_note; do
  v=$(summary_value "$run/summary.txt" "$k")
  if [ -n "$v" ]; then ok "summary has $k"; else bad "summary has $k" "missing"; fi
done
[ "$(summary_value "$run/summary.txt" my_key)" = 42 ] && ok "summary keeps other keys" \
  || bad "summary keeps other keys" "my_key lost"
[ "$(summary_value "$run/summary.txt" segments)" = 2 ] && ok "two segments of 20" \
  || bad "two segments of 20" "segments = $(summary_value "$run/summary.txt" segments)"
awk -v v="$(summary_value "$run/summary.txt" d_b_mm)" 'BEGIN { exit !(v > 7.76 && v < 8.24) }' \
  && ok "D_b within 3 % of 8 mm" || bad "D_b within 3 % of 8 mm" "$(summary_value "$run/summary.txt" d_b_mm)"
awk -v v="$(summary_value "$run/summary.txt" lambda_v_mm)" 'BEGIN { exit !(v > 19.4 && v < 20.6) }' \
  && ok "lambda_V = u_b/f within 3 %" || bad "lambda_V = u_b/f within 3 %" "$(summary_value "$run/summary.txt" lambda_v_mm)"
for f in bubbles.dat tracks.dat bubbles.md; do
  [ -s "$run/$f" ] && ok "wrote $f" || bad "wrote $f" "missing"
done
grep -q '| D_b (mm) | u_b (m/s) | λ_H (mm) | λ_V (mm) | Correlation coefficient |' "$run/bubbles.md" \
  && ok "bubbles.md in Table 1 layout" || bad "bubbles.md in Table 1 layout" "header missing"
[ "$(grep -c '^d_b_mm = ' "$run/summary.txt")" -eq 1 ] && ok "keys replaced, not repeated" \
  || bad "keys replaced, not repeated" "d_b_mm appears twice"

# The grid-study beds at 4 mm: each pattern named by `structure`, and the
# 4 mm lattice gives numbers (no nan) with the default definitions.
for p in lattice:lattice columns:columns layers:layers random:irregular; do
  pat=${p%%:*} want=${p##*:}
  "$VFB" analyze --make-synthetic "$TMP/g-$pat" --pattern "$pat" --dx 0.004 --count 60 > /dev/null
  expect_exit 0 "analyze the 4 mm $pat bed" "$VFB" analyze "$TMP/g-$pat" --no-figure
  got=$(summary_value "$TMP/g-$pat/summary.txt" structure)
  [ "$got" = "$want" ] && ok "4 mm $pat -> $want" || bad "4 mm $pat -> $want" "structure = $got"
done
for k in d_b_mm u_b_m_s lambda_h_mm lambda_v_mm correlation r2_compact lattice_index \
         surface_roughness_mm; do
  v=$(summary_value "$TMP/g-lattice/summary.txt" "$k")
  [ -n "$v" ] && [ "$v" != nan ] && ok "4 mm lattice: $k = $v" || bad "4 mm lattice: $k" "$v"
done
grep -q '^analysis_note = .*r2_compact.*no compact bubble in any frame' "$TMP/g-layers/summary.txt" \
  && ok "layers: the note says why r2_compact is nan" \
  || bad "layers: the note says why r2_compact is nan" "$(grep analysis_note "$TMP/g-layers/summary.txt")"
grep -q '– (no compact bubble in any frame)' "$TMP/g-layers/bubbles.md" \
  && ok "layers: bubbles.md says why" || bad "layers: bubbles.md says why" "no reason printed"
expect_exit 2 "--pattern stripes" "$VFB" analyze --make-synthetic "$TMP/bad-pat" --pattern stripes
expect_stderr "allowed: lattice, columns, layers or random" "pattern: allowed values named"
expect_exit 2 "--dx 0.003 (no divisor of 0.1 m)" "$VFB" analyze --make-synthetic "$TMP/bad-dx" --dx 0.003
expect_exit 0 "--min-area overrides --min-diameter" "$VFB" analyze "$run" --out "$TMP/o5" \
  --no-figure --min-area 2 --min-diameter 0.05
awk -v v="$(summary_value "$TMP/o5/summary.txt" bubbles_per_frame)" 'BEGIN { exit !(v > 10) }' \
  && ok "--min-area: the 50 mm diameter bound is gone" || bad "--min-area overrides" "no bubbles"

# With --out, the figure (when gnuplot is here) and a fresh summary.txt.
expect_exit 0 "analyze into --out with a figure" "$VFB" analyze "$run" --out "$TMP/o2" --figure-frame 3
if command -v gnuplot > /dev/null; then
  [ -s "$TMP/o2/bubbles_frame.png" ] && ok "figure of one frame" || bad "figure of one frame" "no PNG"
fi
[ -s "$TMP/o2/bubbles_frame.gp" ] && ok "editable figure script" || bad "editable figure script" "no .gp"
[ "$(summary_value "$TMP/o2/summary.txt" frames)" = 40 ] && ok "OUT/summary.txt" \
  || bad "OUT/summary.txt" "frames missing"

# Options: periodic off splits the wrapping bubbles; 4-connectivity; region.
expect_exit 0 "options accepted" "$VFB" analyze "$run" --out "$TMP/o3" --no-figure \
  --periodic off --connectivity 4 --min-area 10 --threshold 0.7 --map grayscale --lag 20 \
  --lag-1t 10 --max-jump 0.004 --surface on --region 0,0.1,0,0.09 --segment 10
[ "$(summary_value "$TMP/o3/summary.txt" segments)" = 4 ] && ok "segments of 10" \
  || bad "segments of 10" "$(summary_value "$TMP/o3/summary.txt" segments)"

# Bad input: exit 2, one line naming the problem, nothing written.
mkdir -p "$TMP/badvtk/fields"
printf '# file time_s\n00000.vtk 0\n' > "$TMP/badvtk/fields/index.txt"
printf 'garbage header\n' > "$TMP/badvtk/fields/00000.vtk"
expect_exit 2 "VTK with a bad header" "$VFB" analyze "$TMP/badvtk"
expect_stderr "00000.vtk:1: not a legacy VTK file" "bad VTK named with FILE:LINE"
expect_err_lines 1 "bad VTK: one line"
[ ! -e "$TMP/badvtk/bubbles.dat" ] && ok "bad VTK: nothing written" || bad "bad VTK: nothing written" "bubbles.dat exists"

mkdir -p "$TMP/badpng"
printf 'not a png\n' > "$TMP/badpng/0001.png"
expect_exit 2 "unreadable PNG" "$VFB" analyze --frames "$TMP/badpng" --fps 50 --px 1e-4 --frequency 5
expect_stderr "0001.png: not a PNG file" "unreadable PNG named"
[ ! -e "$TMP/badpng-analysis" ] && ok "unreadable PNG: nothing written" || bad "unreadable PNG: nothing written" "output exists"

if command -v gnuplot > /dev/null; then
  mkdir -p "$TMP/sizes"
  gnuplot -e "set term pngcairo size 60,40; set output '$TMP/sizes/a.png'; unset border; unset tics; plot 0 notitle" 2>/dev/null \
    && gnuplot -e "set term pngcairo size 40,60; set output '$TMP/sizes/b.png'; unset border; unset tics; plot 0 notitle" 2>/dev/null
  expect_exit 2 "frames of different sizes" "$VFB" analyze --frames "$TMP/sizes" --fps 50 --px 1e-4 --frequency 5
  expect_stderr "allowed: frames of one size" "different sizes named"
  [ ! -e "$TMP/sizes-analysis" ] && ok "different sizes: nothing written" || bad "different sizes: nothing written" "output exists"
fi

expect_exit 2 "no run folder" "$VFB" analyze "$TMP/does-not-exist"
expect_exit 2 "--frames without --fps" "$VFB" analyze --frames "$TMP/badpng" --px 1e-4 --frequency 5
expect_exit 2 "--connectivity 6" "$VFB" analyze "$run" --connectivity 6
expect_stderr "allowed: 8 or 4" "connectivity: allowed values named"
expect_exit 2 "--threshold 2" "$VFB" analyze "$run" --threshold 2
expect_exit 2 "--region inverted" "$VFB" analyze "$run" --region 0.1,0,0,1
expect_exit 2 "--region outside the frame" "$VFB" analyze "$run" --region 1,2,0,1 --out "$TMP/o4"
[ ! -e "$TMP/o4" ] && ok "region outside: nothing written" || bad "region outside: nothing written" "output exists"
expect_exit 2 "unknown option" "$VFB" analyze "$run" --bogus 1
expect_exit 0 "--help" "$VFB" analyze --help
# --from skips the start-up transient: 100 frames at 50 fps, from 1 s on: 50 frames
"$VFB" analyze --make-synthetic "$TMP/from" --count 100 > /dev/null
expect_exit 0 "--from 1.0" "$VFB" analyze "$TMP/from" --from 1.0 --no-figure
[ "$(summary_value "$TMP/from/summary.txt" frames)" = 50 ] && ok "--from keeps the frames after T" \
  || bad "--from keeps the frames after T" "frames = $(summary_value "$TMP/from/summary.txt" frames)"
expect_exit 2 "--from past the last frame" "$VFB" analyze "$TMP/from" --from 100 --no-figure --out "$TMP/from2"
[ ! -e "$TMP/from2" ] && ok "--from past the end: nothing written" || bad "--from past the end" "output exists"
finish
