#!/usr/bin/env bash
# Command-line tests of dem.gas = coupled (CFD-DEM with the tfm2d gas solver):
# a short fluidized run of a small slab reports the gas steps and an exchange
# balanced to round-off; 1 and 2 threads give the same bits; the stand-ins
# and gas = none are untouched (tests/dem.sh).
source "$(dirname "$0")/lib.sh"
S=models/dem
common="--set dem.setup=lattice --set dem.particles=600 --set domain.width=0.0025 --set domain.height=0.012
  --set grid.dx=5e-4 --set dem.gas=coupled --set flow.u_over_umf=2 --set run.t_end=0.01
  --set output.interval=0.005 --set dem.stats_interval=1e-3 --set dem.average_window=0.005"
# shellcheck disable=SC2086
expect_exit 0 "coupled gas run" $VFB run $S/settle.scene --out "$TMP/cfd1" $common --set dem.threads=1
sum="$TMP/cfd1/summary.txt"
n=$(summary_value "$sum" gas_steps); e=$(summary_value "$sum" exchange_imbalance_max); p=$(summary_value "$sum" dp_plate_last_Pa)
[ "$n" = 101 ] && ok "gas steps: $n (every dt_cfd over 10 ms, and one at t = 0)" || bad "gas steps" "$n"
if [ -n "$e" ] && awk -v a="$e" 'BEGIN{exit !(a < 1e-12)}'; then ok "exchange imbalance $e / weight"; else bad "exchange imbalance" "$e"; fi
if awk -v a="$p" 'BEGIN{exit !(a > 1 && a < 1000)}'; then ok "plate pressure $p Pa"; else bad "plate pressure" "$p"; fi
# dp_gas column of series.dat is the plate pressure (non-zero once the gas is on)
if awk '!/^#/ && NR > 3 {if ($8 > 0) n++} END{exit !(n > 3)}' "$TMP/cfd1/series.dat"; then ok "series.dat dp_gas filled"; else bad "series.dat" "dp_gas empty"; fi
grep -q "coupled gas (gas2d)" "$TMP/cfd1/log.txt" && ok "log names the coupled gas" || bad "log" "no coupled-gas line"
# threads: the per-particle loops are independent and the face sums serial,
# so 1 and 2 threads give the same bits (short: 2 ms)
for t in 1 2; do
  # shellcheck disable=SC2086
  expect_exit 0 "coupled gas, $t threads" $VFB run $S/settle.scene --out "$TMP/thr$t" $common --set dem.threads=$t --set run.t_end=2e-3
done
cmp -s "$TMP/thr1/particles.csv" "$TMP/thr2/particles.csv" && ok "1 and 2 threads: identical particles" || bad "threads" "1 and 2 threads differ"
# -- checkpoint and restart with the coupled gas under vibration: the split
# run (break off the gas-step grid, restarted on 2 threads) equals the unsplit
vc="$common --set vibration.frequency=5 --set vibration.amplitude=8e-3 --set dem.threads=1 --quiet"
# shellcheck disable=SC2086
expect_exit 0 "coupled, vibrated: unsplit" $VFB run $S/settle.scene --out "$TMP/cA" $vc --set run.t_end=0.016
# shellcheck disable=SC2086
expect_exit 0 "coupled, vibrated: first part" $VFB run $S/settle.scene --out "$TMP/cB" $vc --set run.t_end=0.00823 \
  --set run.checkpoint_interval=0.004
# shellcheck disable=SC2086
expect_exit 0 "coupled, vibrated: restart on 2 threads" $VFB run $S/settle.scene --restart "$TMP/cB" $vc --set run.t_end=0.016 \
  --set dem.threads=2
cmp -s "$TMP/cA/particles.csv" "$TMP/cB/particles.csv" && ok "coupled restart: particles bit for bit" || bad "coupled restart" "particles differ"
cmp -s "$TMP/cA/series.dat" "$TMP/cB/series.dat" && ok "coupled restart: series.dat (plate pressure) identical" || bad "coupled restart" "series differs"
a=$(summary_value "$TMP/cA/summary.txt" dp_plate_last_Pa); b=$(summary_value "$TMP/cB/summary.txt" dp_plate_last_Pa)
[ "$a" = "$b" ] && ok "coupled restart: last plate pressure $a Pa" || bad "coupled restart dp" "$a vs $b"
finish
