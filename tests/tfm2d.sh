# Command-line tests of the tfm2d stage: a short run writes every output;
# --restart resumes bit for bit; bad input is one FILE:LINE message, exit 2,
# nothing written.
source tests/lib.sh

SC=models/tfm2d/settled.scene
SMALL=(--set grid.dx=0.004 --set domain.width=0.032 --set flow.u_over_umf=1.5 --set tfm2d.average_from=0.05)

# a short run: outputs and summary keys (legacy snapshots; the .vti ones: tests/vtk_xml.sh)
expect_exit 0 "tfm2d run (8 x 40, 0.1 s)" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.1 \
  --set output.interval=0.05 --set output.format=vtk-legacy --out "$TMP/a" --quiet
for k in wall_s steps cells cell_updates_per_s solids_mass_rel_drift max_eps_s eps_s_cap dp_over_weight; do
  v=$(summary_value "$TMP/a/summary.txt" "$k")
  if [ -n "$v" ]; then ok "summary has $k"; else bad "summary has $k" "missing"; fi
done
[ "$(summary_value "$TMP/a/summary.txt" status)" = ok ] && ok "status ok" || bad "status ok" "$(cat "$TMP/a/summary.txt")"
drift=$(summary_value "$TMP/a/summary.txt" solids_mass_rel_drift)
awk -v d="$drift" 'BEGIN { exit !(d < 1e-10) }' && ok "solids mass drift $drift < 1e-10" || bad "mass drift" "$drift"
[ -f "$TMP/a/fields/00002.vtk" ] && ok "three snapshots" || bad "three snapshots" "$(ls "$TMP/a/fields")"
grep -q "^TIME 1 1 double" "$TMP/a/fields/00001.vtk" && ok "snapshot has TIME" || bad "TIME" "no TIME field"
grep -q "SCALARS theta double 1" "$TMP/a/fields/00001.vtk" && ok "snapshot has theta" || bad "theta" "missing"
[ "$(grep -vc '^#' "$TMP/a/fields/index.txt")" -eq 3 ] && ok "index lists 3" || bad "index" "$(cat "$TMP/a/fields/index.txt")"
grep -q "dp_plate_Pa" "$TMP/a/timeseries.dat" && ok "time series table" || bad "time series" "no header"

# restart bit for bit: 0.1 s + 0.1 s == 0.2 s
expect_exit 0 "straight run to 0.2 s" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.2 \
  --set run.checkpoint_interval=0.1 --set output.fields=false --out "$TMP/b" --quiet
expect_exit 0 "run to 0.1 s" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.1 \
  --set run.checkpoint_interval=0.1 --set output.fields=false --out "$TMP/c" --quiet
expect_exit 0 "restart to 0.2 s" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.2 \
  --set run.checkpoint_interval=0.1 --set output.fields=false --restart "$TMP/c" --quiet
if cmp -s "$TMP/b/checkpoint.bin" "$TMP/c/checkpoint.bin"; then ok "restart is bit for bit"
else bad "restart is bit for bit" "checkpoints differ"; fi
if cmp -s <(grep -v '^#' "$TMP/b/timeseries.dat") <(grep -v '^#' "$TMP/c/timeseries.dat"); then
  ok "restarted time series equals the straight one"
else bad "restarted time series" "differs"; fi

# bad input: one line FILE:LINE, exit 2, nothing written
cat > "$TMP/bad.scene" <<'EOS'
include = ../../work/main/models/base/glass-238um.scene
[run]
stage = tfm2d
[grid]
dx = 0.003
EOS
sed -i "s|include = .*|include = $(pwd)/models/base/glass-238um.scene|" "$TMP/bad.scene"
expect_exit 2 "dx not dividing the domain: exit 2" "$VFB" run "$TMP/bad.scene" --out "$TMP/bad" --quiet
expect_stderr "bad.scene:5: .*grid.dx|bad.scene:5:" "message names FILE:LINE"
[ ! -e "$TMP/bad" ] && ok "nothing written" || bad "nothing written" "$TMP/bad exists"
expect_exit 2 "negative kinetic.theta_init: exit 2" "$VFB" run "$SC" --set kinetic.theta=pde \
  --set kinetic.theta_init=-1 --out "$TMP/bad2" --quiet
[ ! -e "$TMP/bad2" ] && ok "nothing written (theta_init)" || bad "nothing written" "$TMP/bad2 exists"
expect_exit 2 "unknown wall_friction: exit 2" "$VFB" run "$SC" --set tfm2d.wall_friction=janssen --out "$TMP/bad3" --quiet
expect_stderr "allowed: none\|coulomb|allowed: .*coulomb" "wall_friction message says what is allowed"
expect_exit 2 "gas wall term without walls: exit 2" "$VFB" run "$SC" --set tfm2d.wall_gas_friction=true --out "$TMP/bad4" --quiet
[ ! -e "$TMP/bad4" ] && ok "nothing written (wall_gas_friction)" || bad "nothing written" "$TMP/bad4 exists"

# the depth-averaged wall friction: a short run with the walls and the gas term
expect_exit 0 "wall friction run (0.1 s)" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.1 \
  --set tfm2d.wall_friction=coulomb --set tfm2d.wall_gas_friction=true --set output.fields=false --out "$TMP/w" --quiet
[ "$(summary_value "$TMP/w/summary.txt" status)" = ok ] && ok "wall friction status ok" || bad "wall status" "$(cat "$TMP/w/summary.txt")"

# the granular-temperature equation: runs, Theta in the snapshots, restart bit for bit
PDE=(--set kinetic.theta=pde --set vibration.frequency=5 --set vibration.amplitude=4.5e-3)
expect_exit 0 "pde straight run to 0.1 s" "$VFB" run "$SC" "${SMALL[@]}" "${PDE[@]}" --set run.t_end=0.1 \
  --set run.checkpoint_interval=0.05 --set output.fields=false --out "$TMP/p1" --quiet
[ "$(summary_value "$TMP/p1/summary.txt" status)" = ok ] && ok "pde status ok" || bad "pde status" "$(cat "$TMP/p1/summary.txt")"
expect_exit 0 "pde run to 0.05 s" "$VFB" run "$SC" "${SMALL[@]}" "${PDE[@]}" --set run.t_end=0.05 \
  --set run.checkpoint_interval=0.05 --set output.fields=false --out "$TMP/p2" --quiet
expect_exit 0 "pde restart to 0.1 s" "$VFB" run "$SC" "${SMALL[@]}" "${PDE[@]}" --set run.t_end=0.1 \
  --set run.checkpoint_interval=0.05 --set output.fields=false --restart "$TMP/p2" --quiet
if cmp -s "$TMP/p1/checkpoint.bin" "$TMP/p2/checkpoint.bin"; then ok "pde restart is bit for bit"
else bad "pde restart is bit for bit" "checkpoints differ"; fi
# SIGINT: the run stops after its step with a checkpoint and status interrupted,
# exit 130; --restart finishes it with the same end state as a straight run
"$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=20 --set output.fields=false --out "$TMP/int" --quiet &
pid=$!
for _ in $(seq 1 100); do [ -s "$TMP/int/timeseries.dat" ] && [ "$(wc -l < "$TMP/int/timeseries.dat")" -gt 5 ] && break; sleep 0.1; done
kill -INT $pid
wait $pid; rc=$?
[ $rc -eq 130 ] && ok "SIGINT: exit 130" || bad "SIGINT: exit 130" "exit $rc"
[ "$(summary_value "$TMP/int/summary.txt" status)" = interrupted ] && ok "SIGINT: status interrupted" \
  || bad "SIGINT: status interrupted" "$(head -3 "$TMP/int/summary.txt")"
grep -q "restart" "$TMP/int/summary.txt" && ok "SIGINT: the reason says how to resume" || bad "SIGINT reason" "$(head -3 "$TMP/int/summary.txt")"
[ -s "$TMP/int/checkpoint.bin" ] && ok "SIGINT: checkpoint written" || bad "SIGINT: checkpoint" "none"
# vfb tfm2d-tradeoff on synthetic runs (8 mm voids of the analysis stage's
# lattice, a plate dp of 200 Pa amplitude at 5 Hz): the bubbles with the
# analysis detector and a physical smallest size, the 5 Hz amplitude, the
# errors against the last run, bad options
for r in s1 s2; do
  "$VFB" analyze --make-synthetic "$TMP/$r" --count 40 > /dev/null
  awk 'BEGIN { print "# t dp dpw st h"; for (k = 0; k <= 400; k++) { t = 0.002 * k;
       printf "%.3f %.6f 0 0 %.4f\n", t, 1000 + 200 * sin(2 * 3.141592653589793 * 5 * t), 0.1 } }' \
    > "$TMP/$r/timeseries.dat"
  printf 'wall_s = 8\nt_start_s = 0\nt_reached_s = 0.8\n' > "$TMP/$r/summary.txt"
done
expect_exit 0 "tfm2d-tradeoff of two synthetic runs" "$VFB" tfm2d-tradeoff --out "$TMP/tr" --from 0 --to 0.8 \
  "$TMP/s1" "$TMP/s2"
row=$(grep -v '^#' "$TMP/tr/tfm2d-tradeoff.dat" | head -1)
awk -v r="$row" 'BEGIN { split(r, a, " "); exit !(a[6] >= 1 && a[7] > 7.76 && a[7] < 8.24 && a[8] > 19.4 && a[8] < 20.6) }' \
  && ok "tradeoff: bubbles found, D_b within 3 % of 8 mm, lambda_H of 20 mm" || bad "tradeoff bubbles" "$row"
awk -v r="$row" 'BEGIN { split(r, a, " "); exit !(a[4] > 198 && a[4] < 202 && a[2] == 10) }' \
  && ok "tradeoff: dp amplitude at 5 Hz 200 Pa within 1 %, 10 s wall per simulated s" || bad "tradeoff dp5" "$row"
awk -v r="$row" 'BEGIN { split(r, a, " "); exit !(a[9] == 0 && a[12] == 0 && a[13] == 0) }' \
  && ok "tradeoff: a run against itself has no error" || bad "tradeoff errors" "$row"
expect_exit 0 "tfm2d-tradeoff with bubbles of at least 9 mm" "$VFB" tfm2d-tradeoff --out "$TMP/tr9" \
  --from 0 --to 0.8 --min-d 0.009 "$TMP/s1" "$TMP/s2"
row=$(grep -v '^#' "$TMP/tr9/tfm2d-tradeoff.dat" | head -1)
awk -v r="$row" 'BEGIN { split(r, a, " "); exit !(a[6] == 0) }' \
  && ok "tradeoff: --min-d 9 mm leaves none of the 8 mm voids" || bad "tradeoff --min-d" "$row"
expect_exit 2 "tfm2d-tradeoff --min-d not a number: exit 2" "$VFB" tfm2d-tradeoff --min-d 6mm "$TMP/s1" "$TMP/s2"
expect_stderr "--min-d '6mm' is not a number" "tradeoff: the message names the option"
finish
