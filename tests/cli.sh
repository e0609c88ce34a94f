# Command-line tests of the foundation: usage errors, bad scenes (exit 2, one
# FILE:LINE message, nothing written), check, closures, run and sweep.
. tests/lib.sh
S=models/closures/fig6g.scene

expect_exit 2 "no command" "$VFB"
expect_exit 0 "vfb --help" "$VFB" --help
expect_stdout "sweep" "help lists the commands"
expect_exit 2 "unknown command" "$VFB" frobnicate
expect_stderr "unknown command 'frobnicate'" "unknown command named"
for c in check closures run sweep; do
  expect_exit 0 "vfb $c --help" "$VFB" $c --help
  expect_stdout "usage: vfb $c" "$c --help prints usage"
  expect_exit 2 "vfb $c --bogus" "$VFB" $c --bogus "$S"
  expect_stderr "unknown option '--bogus'" "$c: unknown option named"
done
expect_exit 2 "run without a scene" "$VFB" run
expect_exit 2 "sweep without --vary" "$VFB" sweep "$S"
expect_exit 2 "sweep with a malformed --vary" "$VFB" sweep "$S" --vary friction.delta
expect_exit 2 "sweep --jobs 0" "$VFB" sweep "$S" --vary friction.delta=0.01 --jobs 0

# Bad scenes: exit 2, one line FILE:LINE: ...; allowed: ..., and nothing written
cd "$TMP"
mkdir -p base
printf '[material]\nd_p = 238e-6\n' > base/good.scene
bad_scene() {  # name, expected FILE:LINE prefix, scene text
  printf "$3" > "$1.scene"
  rm -rf runs out
  expect_exit 2 "$1: exit 2" "$OLDPWD/$VFB" run "$1.scene"
  expect_stderr "^$2: .*allowed" "$1: FILE:LINE and what is allowed"
  expect_err_lines 1 "$1: one line"
  if [ -e runs ]; then bad "$1: nothing written" "runs/ was created"; else ok "$1: nothing written"; fi
}
bad_scene unknown-section "unknown-section.scene:3" '[run]\nstage = closures\n[vibrations]\nfrequency = 5\n'
bad_scene unknown-key "unknown-key.scene:2" '[material]\ndiameter = 1e-4\n'
bad_scene malformed "malformed.scene:2" '[material]\nd_p = 0.2.3\n'
bad_scene negative-diameter "negative-diameter.scene:2" '[material]\nd_p = -238e-6\n'
bad_scene eps-max "eps-max.scene:3" '[friction]\n# eps_s,max must stay below 1\neps_s_max = 1.0\n'
bad_scene restitution "restitution.scene:2" '[material]\nrestitution = 1.5\n'
bad_scene delta "delta.scene:2" '[friction]\ndelta = 0\n'
bad_scene twice "twice.scene:4" '[gas]\nrho_g = 1.2\n\nrho_g = 1.3\n'
bad_scene missing-include "missing-include.scene:1" 'include = nowhere.scene\n'
printf 'include = cyc-b.scene\n' > cyc-a.scene
bad_scene cyc-b "./cyc-a.scene:1" 'include = cyc-a.scene\n'
expect_exit 2 "missing scene file" "$OLDPWD/$VFB" check no-such.scene
expect_stderr "^no-such.scene: cannot open scene" "missing file named"
printf '[material]\nd_p = 1e-4\n' > ok.scene
expect_exit 2 "--set out of range" "$OLDPWD/$VFB" run ok.scene --set material.restitution=0
expect_stderr "^--set:1: material.restitution = 0 is out of range; allowed" "--set:N reported"
expect_exit 2 "second --set bad" "$OLDPWD/$VFB" run ok.scene --set friction.delta=0.02 --set gas.nope=1
expect_stderr "^--set:2: unknown key 'nope' in \[gas\]" "--set:2 reported"
if [ -e runs ]; then bad "bad --set writes nothing" "runs/ was created"; else ok "bad --set writes nothing"; fi
# a failed run never overwrites what an earlier run wrote
mkdir -p keep && echo precious > keep/summary.txt
expect_exit 2 "bad input into an existing folder" "$OLDPWD/$VFB" run ok.scene --set material.d_p=-1 --out keep
if [ "$(cat keep/summary.txt)" = precious ]; then ok "existing output kept"; else bad "existing output kept" "summary.txt was overwritten"; fi
cd "$OLDPWD"

# check prints resolved parameters with units, derived numbers and physics
expect_exit 0 "check fig6g" "$VFB" check "$S"
expect_stdout "d_p += 238e-6 +m " "check prints values with units"
expect_stdout "U_mf Wen-Yu +0.04619" "check prints U_mf (Wen-Yu)"
expect_stdout "U_mf Ergun force balance +0.08289" "check prints U_mf (Ergun)"
expect_stdout "Archimedes number Ar +1223.9" "check prints Ar"
expect_stdout "particle relaxation time tau_p +0.437" "check prints tau_p"
expect_stdout "friction +proposed" "check prints the physics switched on"
expect_exit 0 "check with vibration" "$VFB" check "$S" --set vibration.amplitude=4.5e-3
expect_stdout "Gamma = .* 0.4527" "check prints Gamma"
expect_exit 0 "check a DEM scene" "$VFB" check "$S" --set run.stage=dem
expect_stdout "Rayleigh time t_R +3.1999[0-9]*e-05" "check prints the Rayleigh time for DEM"

# check lists the sections that the scene's stage reads; --all lists every one
expect_exit 0 "check --help" "$VFB" check --help
expect_stdout "--all" "check --help documents --all"
T2=models/tfm2d/figS5-proposed.scene
expect_exit 0 "check a tfm2d scene" "$VFB" check "$T2"
expect_stdout '^\[tfm2d\]$' "a tfm2d check lists [tfm2d]"
expect_stdout '^\[friction\]$' "a tfm2d check lists the closures it uses ([friction])"
expect_stdout '^\[output\]$' "a tfm2d check lists [output]"
grep -Eq '^\[(dem|column1d|closures)\]$' "$TMP/out" && bad "a tfm2d check lists no [dem], [column1d] or [closures] keys" "$(grep -E '^\[' "$TMP/out" | tr '\n' ' ')" \
  || ok "a tfm2d check lists no [dem], [column1d] or [closures] keys"
grep -Eq '^  (dt_cfd|umf_cells|particles|gamma_dot) ' "$TMP/out" && bad "a tfm2d check prints no dem, column1d or closures key" "$(grep -E '^  (dt_cfd|umf_cells|particles|gamma_dot) ' "$TMP/out")" \
  || ok "a tfm2d check prints no dem, column1d or closures key"
expect_stdout "U_mf Wen-Yu" "a tfm2d check still prints the derived numbers"
expect_exit 0 "check --all of a tfm2d scene" "$VFB" check "$T2" --all
expect_stdout '^\[dem\]$' "check --all lists [dem]"
expect_stdout '^\[column1d\]$' "check --all lists [column1d]"
expect_stdout '^  umf_cells ' "check --all prints column1d.umf_cells"
expect_stdout '^  dt_cfd ' "check --all prints dem.dt_cfd"
expect_exit 0 "check a dem scene" "$VFB" check models/dem/settle.scene
expect_stdout '^\[dem\]$' "a dem check lists [dem]"
grep -Eq '^\[(tfm2d|column1d|friction)\]$' "$TMP/out" && bad "a dem check lists no [tfm2d], [column1d] or [friction]" "$(grep -E '^\[' "$TMP/out" | tr '\n' ' ')" \
  || ok "a dem check lists no [tfm2d], [column1d] or [friction]"

# closures: Fig. 6G table
expect_exit 0 "closures" "$VFB" closures "$S" --out "$TMP/f6"
head=$(grep -v '^# [A-Z(i]' "$TMP/f6/fig6g.dat" | head -1)
[ "$head" = "# eps_s p_schaeffer p_srivastava p_proposed" ] && ok "fig6g.dat header" || bad "fig6g.dat header" "$head"
rows=$(grep -vc '^#' "$TMP/f6/fig6g.dat")
[ "$rows" -ge 400 ] && ok "fig6g.dat has >= 400 rows ($rows)" || bad "fig6g.dat rows" "$rows"
[ -s "$TMP/f6/fig6g.png" ] && ok "fig6g.png written" || bad "fig6g.png" "missing"
[ -s "$TMP/f6/fig6g.gp" ] && ok "fig6g.gp written" || bad "fig6g.gp" "missing"
awk '!/^#/ { if ($1 < 0.45 - 1e-9 || $1 > 0.66 + 1e-9) bad = 1 } END { exit bad }' "$TMP/f6/fig6g.dat" \
  && ok "fig6g.dat spans 0.45..0.66" || bad "fig6g.dat range" "outside 0.45..0.66"

# run (stage closures) and its summary
expect_exit 0 "run closures stage" "$VFB" run "$S" --out "$TMP/run" --quiet
sum="$TMP/run/summary.txt"
[ "$(summary_value "$sum" status)" = ok ] && ok "summary status ok" || bad "summary status" "$(cat "$sum")"
[ -n "$(summary_value "$sum" wall_s)" ] && ok "summary wall_s" || bad "summary wall_s" "missing"
[ -s "$TMP/run/scene.resolved" ] && ok "scene.resolved written" || bad "scene.resolved" "missing"
expect_exit 0 "scene.resolved parses again" "$VFB" check "$TMP/run/scene.resolved"
awk -v c="$(summary_value "$sum" eps_s_cap_proposed)" 'BEGIN { exit !(c > 0.6300 && c < 0.6308) }' \
  && ok "eps_s_cap_proposed ~ 0.630" || bad "eps_s_cap_proposed" "$(summary_value "$sum" eps_s_cap_proposed)"

# sweep: two values of delta x two of eps_s_minf, 2 at a time
expect_exit 0 "sweep" "$VFB" sweep "$S" --vary friction.delta=0.005,0.01 --vary friction.eps_s_minf=0.45,0.5 --jobs 2 --out "$TMP/sw"
n=$(grep -vc '^#' "$TMP/sw/sweep.dat")
[ "$n" -eq 4 ] && ok "sweep.dat has 4 runs" || bad "sweep.dat rows" "$n"
grep -q '^# run friction.delta friction.eps_s_minf ok ' "$TMP/sw/sweep.dat" && ok "sweep.dat header" || bad "sweep.dat header" "$(sed -n 2p "$TMP/sw/sweep.dat")"
# delta enters the proposed cap: eps_cap = 0.63 - delta + (14291/1e24)^(1/10), so cap(0.005) - cap(0.01) = 0.005
col=$(sed -n 2p "$TMP/sw/sweep.dat" | tr ' ' '\n' | grep -nx 'eps_s_cap_proposed' | cut -d: -f1); col=$((col - 1))
awk -v c="$col" '!/^#/ && $3 == 0.5 { v[$2] = $c } END { d = v[0.005] - v[0.01]; exit !(d > 0.00499 && d < 0.00501) }' "$TMP/sw/sweep.dat" \
  && ok "sweep shows eps_cap shifting with delta" || bad "sweep values" "$(cat "$TMP/sw/sweep.dat")"
[ -s "$TMP/sw/sweep.png" ] && ok "sweep.png" || bad "sweep.png" "missing"
expect_exit 2 "sweep with a bad value writes nothing" "$VFB" sweep "$S" --vary friction.delta=0.01,-1 --out "$TMP/sw2"
[ -e "$TMP/sw2" ] && bad "sweep bad value" "folder created" || ok "sweep bad value: nothing written"
finish
