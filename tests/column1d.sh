# Command-line tests of the column1d stage: a run's summary keys, a CVODE
# failure that keeps what was written, bad input, the U_mf run.
source tests/lib.sh
S=models/column1d/static.scene
FAST="--set column1d.cells=40 --set column1d.figures=false --quiet"

expect_exit 0 "static run" "$VFB" run $S $FAST --set run.t_end=0.5 --out "$TMP/static"
for k in solids_mass_rel_drift max_eps_s eps_s_cap dp_over_weight cvode_steps; do
  v=$(summary_value "$TMP/static/summary.txt" $k)
  if [ -n "$v" ]; then ok "summary has $k ($v)"; else bad "summary has $k" "missing"; fi
done
drift=$(summary_value "$TMP/static/summary.txt" solids_mass_rel_drift)
awk -v d="$drift" 'BEGIN { exit !(d < 1e-10) }' && ok "mass drift $drift < 1e-10" || bad "mass drift" "$drift"
grep -q "CVODE: .* steps" "$TMP/static/log.txt" && ok "CVODE statistics in the log" || bad "log" "no CVODE line"

expect_exit 1 "impossible tolerance fails" "$VFB" run $S $FAST --set column1d.rtol=1e-14 \
  --set column1d.atol=1e-30 --set column1d.max_steps=1000 --out "$TMP/fail"
grep -Eq "^reason = column1d: CVODE failed at t = [0-9.e-]+ s with flag -1 \(CV_TOO_MUCH_WORK\)" \
  "$TMP/fail/summary.txt" && ok "reason names t and the flag" || bad "reason" "$(grep reason "$TMP/fail/summary.txt")"
[ "$(summary_value "$TMP/fail/summary.txt" status)" = failed ] && ok "summary says failed" || bad "status" "not failed"
n=$(grep -vc '^#' "$TMP/fail/series.dat")
[ "$n" -ge 2 ] && ok "series.dat kept ($n rows)" || bad "series kept" "empty"

expect_exit 2 "bed taller than the column" "$VFB" run $S --set bed.height=0.2 --out "$TMP/bad"
expect_stderr "^--set:1: .*bed.height|bed.height" "bad input names the key"
expect_err_lines 1 "one line"
[ ! -e "$TMP/bad" ] && ok "nothing written" || bad "nothing written" "$TMP/bad exists"

expect_exit 0 "check prints eps_s_cap" "$VFB" check models/column1d/vibrated-proposed.scene
expect_stdout "eps_s_cap \(proposed, p_f = 10 W\) = 0.630" "eps_s_cap of the proposed model"

expect_exit 0 "umf run" "$VFB" run models/column1d/umf.scene $FAST --out "$TMP/umf"
for k in u_mf_measured eps_s_mf u_mf_wen_yu u_mf_ergun; do
  v=$(summary_value "$TMP/umf/summary.txt" $k)
  if [ -n "$v" ]; then ok "umf summary has $k ($v)"; else bad "umf summary has $k" "missing"; fi
done
# checkpoint and restart: the continuation agrees with an uninterrupted run
V=models/column1d/vibrated-srivastava.scene
CK="--set column1d.cells=40 --set column1d.figures=false --set run.checkpoint_interval=0.25 --quiet"
expect_exit 0 "run with checkpoints" "$VFB" run $V $CK --set run.t_end=0.6 --out "$TMP/rs"
grep -q "^t = 0.5$" "$TMP/rs/checkpoint.txt" && ok "checkpoint at t = 0.5" || bad "checkpoint" "$(head -3 "$TMP/rs/checkpoint.txt")"
expect_exit 0 "restart to t = 1" "$VFB" run $V $CK --set run.t_end=1.0 --restart "$TMP/rs"
expect_exit 0 "uninterrupted run to t = 1" "$VFB" run $V $CK --set run.t_end=1.0 --out "$TMP/full"
d=$(paste <(grep -v '^#' "$TMP/rs/final.dat" | awk '{print $2}') <(grep -v '^#' "$TMP/full/final.dat" | awk '{print $2}') |
    awk '{d = $1 - $2; if (d < 0) d = -d; if (d > m) m = d} END {print m + 0}')
awk -v d="$d" 'BEGIN { exit !(d < 1e-3) }' && ok "restarted eps_s agrees to $d" || bad "restart agreement" "$d"
n1=$(grep -vc '^#' "$TMP/rs/series.dat"); n2=$(grep -vc '^#' "$TMP/full/series.dat")
[ "$n1" -eq "$n2" ] && ok "series.dat has the same $n1 rows" || bad "series rows" "$n1 vs $n2"
expect_exit 2 "restart with other cells" "$VFB" run $V $CK --set column1d.cells=80 --set run.t_end=1.0 --restart "$TMP/rs" --out "$TMP/rs2"
expect_stderr "of another scene \(column1d.cells: the checkpoint.s 40, this scene.s 80\)" "restart mismatch message"
[ ! -e "$TMP/rs2" ] && ok "refused restart writes nothing" || bad "refused restart writes nothing" "$(ls "$TMP/rs2")"

expect_exit 0 "tradeoff" "$VFB" tradeoff $S --grid 10,20 --rtol 1e-3,1e-4 --set run.t_end=0.2 --out "$TMP/trade"
rows=$(grep -Ec '^[0-9]' "$TMP/trade/column1d-tradeoff.dat")
[ "$rows" -eq 4 ] && ok "tradeoff table has 4 rows" || bad "tradeoff rows" "$rows"
expect_exit 2 "tradeoff: grid must divide the finest" "$VFB" tradeoff $S --grid 10,15
finish
