# Command-line tests of the layer around the solvers: a run never says it
# wrote what it did not, bad input writes nothing and costs no earlier run.
# Each block reproduces one report of the reliability issue (tests/README.md
# lists them with the check names).
. tests/lib.sh
F=models/tfm2d/figS5-proposed.scene
SC=models/tfm2d/settled.scene
# 8 x 40 cells of 4 mm, U_mf by Wen-Yu (no U_mf column): a run of 0.05 s in well under a
# second; legacy ASCII snapshots, which the checks below edit
SMALL=(--set grid.dx=0.004 --set domain.width=0.032 --set flow.u_over_umf=1.5 --set output.format=vtk-legacy
  --set tfm2d.average_from=0.01 --set flow.u_mf_model=wen_yu --quiet)

# nothing_written NAME DIR: DIR was not created
nothing_written() { if [ -e "$2" ]; then bad "$1" "$2 exists: $(ls "$2" | head -5 | tr '\n' ' ')"; else ok "$1"; fi; }
# same_file NAME A B
same_file() { if cmp -s "$2" "$3"; then ok "$1"; else bad "$1" "$2 changed"; fi; }

# -- 1. grid sizes: refused in floating point before any int is made
expect_exit 2 "1: a 4.3e9-cell-wide grid is refused" "$VFB" run $F --set grid.dx=0.008 --set run.t_end=0.01 \
  --set domain.width=34359738.392 --out "$TMP/wrap"
expect_stderr "^--set:[0-9]+: a grid of 4.295e\+09 x 20 cells needs about .* GB of memory, the machine has .* GB" \
  "1: the refusal names --set:N, the cells and the memory"
nothing_written "1: nothing written" "$TMP/wrap"
expect_exit 2 "1: check --set grid.dx=1e-7 is refused" "$VFB" check $F --set grid.dx=1e-7
expect_stderr "^--set:1: a grid of 2e\+06 x 1.6e\+06 cells" "1: check names the grid"

# -- 10. stage checks in vfb check and before anything is written
for s in bed.eps_s_init=0.7 domain.width=1e20; do
  expect_exit 2 "10: run --set $s exits 2" "$VFB" run $F --set $s --out "$TMP/early"
  expect_err_lines 1 "10: $s: one message"
  expect_stderr "^--set:1: " "10: $s: blames the override"
  nothing_written "10: $s: nothing written" "$TMP/early"
  expect_exit 2 "10: check --set $s exits 2" "$VFB" check $F --set $s
done

# -- 2. checkpoints carry a version, the scene identity, the size, a checksum
expect_exit 0 "2: a run with a checkpoint" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.05 \
  --set output.fields=false --out "$TMP/r"
cp -r "$TMP/r" "$TMP/r0"
# patch.py FILE WHAT VALUE [fix]: a double of the checkpoint (t = the clock,
# eps = eps_s of cell (0, 0)) set to VALUE; with `fix` the checksum is made
# to match again (as a careless tool would), so that the field checks see it
cat > "$TMP/patch.py" <<'EOF'
import struct, sys
path, what, value = sys.argv[1], sys.argv[2], float(sys.argv[3])
b = bytearray(open(path, 'rb').read())
magic, version, nx, nz, nstate, id_len, extra_n, size, id_hash = struct.unpack_from('<IIiiIIQQQ', b, 0)
body = 48 + id_len
stride = nx + 4
off = body if what == 't' else body + 48 + 8 * (2 * stride + 2)
struct.pack_into('<d', b, off, value)
if len(sys.argv) > 4:
    h = 0xcbf29ce484222325
    for c in bytes(b[:-8]):
        h = ((h ^ c) * 0x100000001b3) & 0xffffffffffffffff
    struct.pack_into('<Q', b, len(b) - 8, h)
open(path, 'wb').write(b)
EOF
restart_refused() {  # name, regex of the message, extra vfb arguments
  local name=$1 re=$2; shift 2
  expect_exit 2 "$name: exit 2" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.1 --set output.fields=false \
    --restart "$TMP/r" "$@"
  expect_stderr "$re" "$name: says what differs"
  same_file "$name: summary.txt untouched" "$TMP/r/summary.txt" "$TMP/r0/summary.txt"
  same_file "$name: scene.resolved untouched" "$TMP/r/scene.resolved" "$TMP/r0/scene.resolved"
  cp "$TMP/r0/checkpoint.bin" "$TMP/r/checkpoint.bin"
}
for v in nan 1e300 -5; do
  python3 "$TMP/patch.py" "$TMP/r/checkpoint.bin" t $v
  restart_refused "2: time $v" "checksum does not match"
  python3 "$TMP/patch.py" "$TMP/r/checkpoint.bin" t $v fix
  restart_refused "2: time $v, checksum mended" "checkpoint's time .* is not a time of a run"
done
python3 "$TMP/patch.py" "$TMP/r/checkpoint.bin" eps nan fix
restart_refused "2: eps_s NaN, checksum mended" "eps_s = nan at cell \(0, 0\) is not finite"
python3 "$TMP/patch.py" "$TMP/r/checkpoint.bin" eps 1.5 fix
restart_refused "2: eps_s 1.5, checksum mended" "eps_s = 1.5 at cell \(0, 0\) is out of range"
printf 'garbage' >> "$TMP/r/checkpoint.bin"
restart_refused "2: bytes appended" "has [0-9]+ bytes, its header says [0-9]+"
head -c 2000 "$TMP/r0/checkpoint.bin" > "$TMP/r/checkpoint.bin"
restart_refused "2: truncated" "has 2000 bytes, its header says"
restart_refused "2: another scene on the same grid" \
  "of another scene \(friction.model: the checkpoint's proposed, this scene's schaeffer\)" \
  --set friction.model=schaeffer
expect_exit 0 "2: the untouched checkpoint restarts" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.06 \
  --set output.fields=false --restart "$TMP/r"
rm -rf "$TMP/r" && cp -r "$TMP/r0" "$TMP/r"

# -- 2. dem and column1d: the envelope of core/checkpoint.h (version, scene
# identity, size, checksum) around their state, the fields checked on load
# ckpatch.py FILE WHAT VALUE [fix]: t = the clock, eps = dem: x of particle 0,
# column1d: eps_s of cell 0; `fix` mends the checksum
cat > "$TMP/ckpatch.py" <<'EOF'
import struct, sys
path, what, value = sys.argv[1], sys.argv[2], sys.argv[3]
b = open(path, 'rb').read()
l1 = b.index(b'\n') + 1
l2 = b.index(b'\n', l1) + 1
idn = int(b[l1:l2].split()[1])
l3 = b.index(b'\n', l2 + idn) + 1
bodyn = int(b[l2 + idn:l3].split()[1])
head, body = b[:l2 + idn], bytearray(b[l3:l3 + bodyn])
if b.startswith(b'vfb checkpoint dem '):
    struct.pack_into('<d', body, 28 if what == 't' else 60, float(value))
else:
    lines = bytes(body).split(b'\n')
    k = [i for i, x in enumerate(lines) if x.startswith(b't = ')][0] if what == 't' else lines.index(b'y') + 1
    lines[k] = (b't = ' if what == 't' else b'') + value.encode()
    body = bytearray(b'\n'.join(lines))
out = head + b'body %d\n' % len(body) + bytes(body)
if len(sys.argv) > 4:
    h = 0xcbf29ce484222325
    for c in out:
        h = ((h ^ c) * 0x100000001b3) & 0xffffffffffffffff
    out += b'checksum %016x\n' % h
else:
    out += b[l3 + bodyn:]
open(path, 'wb').write(out)
EOF
DEM=(models/dem/settle.scene --set dem.particles=600 --set domain.width=0.0025 --set dem.threads=1 --quiet)
COL=(models/column1d/vibrated-srivastava.scene --set column1d.cells=40 --set column1d.figures=false
  --set run.checkpoint_interval=0.1 --quiet)
expect_exit 0 "2: dem: a run with a checkpoint" "$VFB" run "${DEM[@]}" --set run.t_end=0.002 --out "$TMP/dk"
expect_exit 0 "2: column1d: a run with a checkpoint" "$VFB" run "${COL[@]}" --set run.t_end=0.15 --out "$TMP/ck"
cp -r "$TMP/dk" "$TMP/dk0" && cp -r "$TMP/ck" "$TMP/ck0"
# stage_refused NAME ARGS-ARRAY DIR CHECKPOINT REGEX [vfb arguments]: a restart
# from $TMP/DIR exits 2, says REGEX and touches nothing there
stage_refused() {
  local name=$1 dir=$3 ckf=$4 re=$5
  local -n sargs=$2
  shift 5
  expect_exit 2 "$name: exit 2" "$VFB" run "${sargs[@]}" --restart "$TMP/$dir" "$@"
  expect_stderr "$re" "$name: says what differs"
  for k in summary.txt scene.resolved log.txt; do
    same_file "$name: $k untouched" "$TMP/$dir/$k" "$TMP/${dir}0/$k"
  done
  cp "$TMP/${dir}0/$ckf" "$TMP/$dir/$ckf"
}
for s in "dem DEM dk checkpoint.bin material.rho_p=3000 material.rho_p: the checkpoint's 2500, this scene's 3000" \
  "column1d COL ck checkpoint.txt friction.model=schaeffer friction.model: the checkpoint's srivastava, this scene's schaeffer"; do
  read -r n S d ckf other what <<< "$s"
  f="$TMP/$d/$ckf"
  for v in nan -5; do
    python3 "$TMP/ckpatch.py" "$f" t $v
    stage_refused "2: $n: time $v" $S $d $ckf "checksum does not match"
    python3 "$TMP/ckpatch.py" "$f" t $v fix
    stage_refused "2: $n: time $v, checksum mended" $S $d $ckf "checkpoint's time $v s is not a time of a run"
  done
  python3 "$TMP/ckpatch.py" "$f" eps nan fix
  stage_refused "2: $n: a field NaN, checksum mended" $S $d $ckf "checkpoint's (position|eps_s) = nan .* is not finite"
  python3 "$TMP/ckpatch.py" "$f" eps 1.5 fix
  [ $n = column1d ] && stage_refused "2: $n: eps_s 1.5, checksum mended" $S $d $ckf "eps_s = 1.5 of cell 0 is out of range"
  cp "$TMP/${d}0/$ckf" "$f"
  printf 'garbage' >> "$f"
  stage_refused "2: $n: bytes appended" $S $d $ckf "has [0-9]+ bytes, its header says [0-9]+"
  head -c 2000 "$TMP/${d}0/$ckf" > "$f"
  stage_refused "2: $n: truncated" $S $d $ckf "has 2000 bytes, its header says"
  stage_refused "2: $n: another scene" $S $d $ckf "of another scene \($what\)" --set "$other"
done
stage_refused "2: dem: run.t_end below the checkpoint's time" DEM dk checkpoint.bin \
  "is at t = 0.002 s, after run.t_end = 0.001 s" --set run.t_end=0.001
expect_exit 0 "2: dem: the untouched checkpoint restarts" "$VFB" run "${DEM[@]}" --set run.t_end=0.003 \
  --restart "$TMP/dk"
expect_exit 0 "2: column1d: the untouched checkpoint restarts" "$VFB" run "${COL[@]}" --set run.t_end=0.2 \
  --restart "$TMP/ck"

# -- 3. a refused restart touches nothing
restart_refused "3: restart with another grid" "of another scene \(grid.dx" --set grid.dx=0.008
restart_refused "3: restart into another --out" "of another scene" --set friction.model=schaeffer --out "$TMP/r3"
nothing_written "3: the other --out is not created" "$TMP/r3"
restart_refused "13/3: run.t_end below the checkpoint's time" "is at t = 0.05 s, after run.t_end = 0.01 s" \
  --set run.t_end=0.01

# -- 13. --restart of a missing or empty folder creates nothing
expect_exit 2 "13: --restart of a missing folder" "$VFB" run $SC "${SMALL[@]}" --restart "$TMP/none"
nothing_written "13: the missing folder is not created" "$TMP/none"
mkdir "$TMP/empty"
expect_exit 2 "13: --restart of an empty folder" "$VFB" run $SC "${SMALL[@]}" --restart "$TMP/empty"
[ -z "$(ls -A "$TMP/empty")" ] && ok "13: the empty folder stays empty" || bad "13: empty folder" "$(ls "$TMP/empty")"
expect_exit 2 "13: --restart with a stage without checkpoints" "$VFB" run models/closures/fig6g.scene \
  --restart "$TMP/r"
expect_stderr "has no checkpoints" "13: says the stage has none"

# -- S3: --restart D --out D/ appends to the log
n0=$(wc -l < "$TMP/r/log.txt")
expect_exit 0 "S3: --restart D --out D/" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.06 --set output.fields=false \
  --restart "$TMP/r" --out "$TMP/r/"
n1=$(wc -l < "$TMP/r/log.txt")
[ "$n1" -gt "$n0" ] && ok "S3: log.txt kept and appended ($n0 -> $n1 lines)" || bad "S3: log.txt" "$n0 -> $n1 lines"

# -- 5. --out of an earlier run: refused, --force clears it
expect_exit 0 "5: a run with 6 snapshots" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.05 \
  --set output.interval=0.01 --out "$TMP/o"
cp "$TMP/o/summary.txt" "$TMP/o-summary"
expect_exit 2 "5: the same --out again is refused" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.05 --out "$TMP/o"
expect_stderr "output folder '.*/o' is not empty .* --force" "5: names the folder and --force"
same_file "5: the earlier run is kept" "$TMP/o/summary.txt" "$TMP/o-summary"
expect_exit 0 "5: --force" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.05 --set output.interval=0.025 \
  --out "$TMP/o" --force
[ ! -e "$TMP/o/fields/00005.vtk" ] && [ -e "$TMP/o/fields/00002.vtk" ] && ok "5: --force leaves no stale snapshot" \
  || bad "5: stale snapshots" "$(ls "$TMP/o/fields")"
mkdir -p "$TMP/notrun" && echo mine > "$TMP/notrun/notes.txt"
expect_exit 2 "5: --force refuses a folder that is not a run" "$VFB" run $SC "${SMALL[@]}" --out "$TMP/notrun" --force
[ "$(cat "$TMP/notrun/notes.txt")" = mine ] && ok "5: the other folder is kept" || bad "5: other folder" "changed"

# -- 4. write errors: a file size limit (EFBIG) stands in for a full disk
wr() { (trap '' XFSZ; ulimit -f 40; exec "$VFB" run $SC "${SMALL[@]}" --set domain.width=0.064 --set run.t_end=0.02 "$@"); }
wr --out "$TMP/full" > "$TMP/out" 2> "$TMP/err"; rc=$?
[ $rc -eq 1 ] && ok "4: a failed snapshot write exits 1" || bad "4: exit 1" "exit $rc"
[ "$(summary_value "$TMP/full/summary.txt" status)" = failed ] && ok "4: status = failed" \
  || bad "4: status" "$(head -3 "$TMP/full/summary.txt")"
grep -Eq "^reason = .*cannot write '.*fields/0000[0-9].vtk': File too large" "$TMP/full/summary.txt" \
  && ok "4: the reason names the path and errno" || bad "4: reason" "$(grep reason "$TMP/full/summary.txt")"
grep -q finished "$TMP/err" && bad "4: no 'finished'" "$(tail -1 "$TMP/err")" || ok "4: does not say finished"
wr --out "$TMP/full2" --set output.fields=false > "$TMP/out" 2> "$TMP/err"; rc=$?
[ $rc -eq 1 ] && ok "4: a failed checkpoint write exits 1" || bad "4: checkpoint exit 1" "exit $rc"
grep -Eq "^reason = .*checkpoint.bin.tmp.*File too large" "$TMP/full2/summary.txt" \
  && ok "4: the reason names the checkpoint" || bad "4: checkpoint reason" "$(grep reason "$TMP/full2/summary.txt")"
[ ! -e "$TMP/full2/checkpoint.bin.tmp" ] && [ ! -e "$TMP/full2/checkpoint.bin" ] \
  && ok "4: no partial checkpoint left" || bad "4: partial checkpoint" "$(ls "$TMP/full2")"

# -- 6. vfb analyze refuses a blown-up or overpacked snapshot
expect_exit 0 "6: a run with snapshots" "$VFB" run $SC "${SMALL[@]}" --set run.t_end=0.04 \
  --set output.interval=0.01 --out "$TMP/a"
for v in nan inf 1.5; do
  rm -rf "$TMP/a6" && cp -r "$TMP/a" "$TMP/a6"
  # the third value of the eps_s block (cell (2, 0))
  awk -v v=$v '/^SCALARS eps_s/ { s = 1; print; next } s == 1 && /^LOOKUP/ { s = 2; print; next }
    s == 2 { $3 = v; s = 3 } { print }' "$TMP/a/fields/00002.vtk" > "$TMP/a6/fields/00002.vtk"
  expect_exit 2 "6: analyze with eps_s = $v exits 2" "$VFB" analyze "$TMP/a6" --out "$TMP/a6/an" --no-figure
  expect_stderr "00002.vtk: eps_s = .* in cell \(2, 0\)" "6: $v: names the file and the first bad cell"
done

# -- 7. includes and scenes: regular files only
expect_exit 2 "7: vfb check /dev/zero" "$VFB" check /dev/zero
expect_stderr "^/dev/zero: the scene is not a regular file" "7: /dev/zero named"
printf 'include = /dev/zero\n' > "$TMP/z.scene"
expect_exit 2 "7: include = /dev/zero" "$VFB" check "$TMP/z.scene"
expect_stderr "z.scene:1: included file '/dev/zero' is not a regular file" "7: the including line named"
mkfifo "$TMP/fifo" && printf 'include = fifo\n' > "$TMP/f.scene"
expect_exit 2 "7: an included FIFO does not hang" timeout 20 "$VFB" check "$TMP/f.scene"
printf 'include = ..\n' > "$TMP/d.scene"
expect_exit 2 "S3: a folder as include" "$VFB" check "$TMP/d.scene"
expect_stderr "d.scene:1: included file .* is a folder" "S3: a folder: the including line named"
head -c 1100000 /dev/zero | tr '\0' '#' > "$TMP/big.scene"
expect_exit 2 "7: a scene over the size limit" "$VFB" check "$TMP/big.scene"

# -- 8. output intervals are bounded
expect_exit 2 "8: output.interval = 1e-9" "$VFB" run $F --set output.interval=1e-9 --out "$TMP/i8"
expect_stderr "output.interval = 1e-09 s is below tfm2d.dt_min" "8: interval below dt_min named"
expect_exit 2 "8: tfm2d.series_interval = 1e-12" "$VFB" check $F --set tfm2d.series_interval=1e-12
expect_exit 2 "8: snapshots that do not fit the disk" "$VFB" run $F --set output.interval=1e-6 --out "$TMP/i8"
expect_stderr "would write about .* GB into .* GB are free" "8: the estimate is given"
nothing_written "8: nothing written" "$TMP/i8"
expect_exit 2 "8: dem output.interval below dem.dt" "$VFB" check models/dem/settle.scene --set output.interval=1e-7

# -- 11. sweep: every combination checked before the first run
expect_exit 2 "11: sweep with an invalid second value" "$VFB" sweep $F --vary bed.eps_s_init=0.55,0.7 --out "$TMP/sw"
expect_stderr "combination 1 \(bed.eps_s_init=0.7\): .*eps_s_init = 0.7 is not below" "11: names the combination"
nothing_written "11: nothing run" "$TMP/sw"
expect_exit 2 "11: a key in two --vary" "$VFB" sweep models/closures/fig6g.scene --vary friction.delta=0.01 \
  --vary friction.delta=0.02 --out "$TMP/sw"
nothing_written "11: nothing run (two --vary)" "$TMP/sw"

# -- 12. SIGINT and SIGTERM in every stage: a record, a checkpoint, 130/143
# sig NAME SIGNAL CODE DIR ready-file CMD...: start CMD, wait for ready-file to grow, send SIGNAL
sig() {
  local name=$1 s=$2 code=$3 dir=$4 ready=$5; shift 5
  "$@" > /dev/null 2>&1 &
  local pid=$!
  for _ in $(seq 1 200); do [ -s "$dir/$ready" ] && break; sleep 0.05; done
  sleep 0.3
  kill -$s $pid
  wait $pid; local rc=$?
  [ $rc -eq "$code" ] && ok "12: $name: exit $code" || bad "12: $name: exit $code" "exit $rc"
  [ "$(summary_value "$dir/summary.txt" status)" = interrupted ] && ok "12: $name: status interrupted" \
    || bad "12: $name: status" "$(head -3 "$dir/summary.txt" 2>&1)"
}
sig "column1d SIGINT" INT 130 "$TMP/c1" series.dat "$VFB" run models/column1d/vibrated-srivastava.scene \
  --set run.t_end=100 --set column1d.figures=false --out "$TMP/c1" --quiet
[ -s "$TMP/c1/checkpoint.txt" ] && ok "12: column1d: checkpoint written" || bad "12: column1d checkpoint" "none"
grep -q "resume with" "$TMP/c1/summary.txt" && ok "12: column1d: says how to resume" || bad "12: column1d reason" "$(grep reason "$TMP/c1/summary.txt")"
expect_exit 0 "12: column1d: the interrupted run resumes" "$VFB" run models/column1d/vibrated-srivastava.scene \
  --set run.t_end="$(awk '/^t = / { print $3 + 0.05 }' "$TMP/c1/checkpoint.txt")" --set column1d.figures=false \
  --restart "$TMP/c1" --out "$TMP/c1/" --quiet
[ "$(grep -v '^#' "$TMP/c1/series.dat" | head -1 | awk '{print $1 + 0}')" = 0 ] \
  && ok "12/S3: column1d resumed with --out D/ keeps its series from t = 0" \
  || bad "12/S3: column1d series" "$(grep -v '^#' "$TMP/c1/series.dat" | head -2)"
sig "column1d SIGTERM" TERM 143 "$TMP/c2" series.dat "$VFB" run models/column1d/vibrated-srivastava.scene \
  --set run.t_end=100 --set column1d.figures=false --out "$TMP/c2" --quiet
sig "dem SIGINT" INT 130 "$TMP/d1" log.txt "$VFB" run models/dem/settle.scene --set dem.particles=600 \
  --set domain.width=0.0025 --set dem.threads=1 --set run.t_end=100 --out "$TMP/d1" --quiet
[ -s "$TMP/d1/checkpoint.bin" ] && ok "12: dem: checkpoint written" || bad "12: dem checkpoint" "none"
sig "the U_mf column of a tfm2d run" INT 130 "$TMP/u1" log.txt "$VFB" run $F --set run.t_end=100 --out "$TMP/u1" --quiet

# -- 13. binary and path input
printf '[vibration]\nfrequency = 5\0junk\n' > "$TMP/nul.scene"
expect_exit 2 "13: a NUL byte" "$VFB" check "$TMP/nul.scene"
expect_stderr "nul.scene:2: a NUL byte" "13: the NUL byte's line named"
printf '[vibration] junk\nfrequency = 5\n' > "$TMP/hdr.scene"
expect_exit 2 "13: [vibration] junk" "$VFB" check "$TMP/hdr.scene"
expect_stderr "hdr.scene:1: text after the section header" "13: text after the header named"
expect_exit 2 "13: run.name=../../x" "$VFB" run models/closures/fig6g.scene --set run.name=../../x
expect_stderr "^--set:1: run.name '../../x' is not a plain folder name" "13: run.name named"
expect_exit 2 "13: a run.name with a newline" "$VFB" check models/closures/fig6g.scene --set "run.name=a
b"
expect_exit 2 "13: dem.particle_file=/dev/zero does not hang" timeout 20 "$VFB" check models/dem/settle.scene \
  --set dem.setup=file --set dem.particle_file=/dev/zero
expect_stderr "not a regular file" "13: the particle file named"

# -- S3: numbers and overrides
expect_exit 2 "S3: hex numbers refused" "$VFB" check $F --set material.d_p=0x10
expect_stderr "not a number in decimal notation" "S3: hex: says decimal"
expect_exit 0 "S3: a trailing blank in --set" "$VFB" check $F --set "material.d_p=2.38e-4 "
expect_exit 0 "S3: 1e-320 is a finite number" "$VFB" check $F --set vibration.amplitude=1e-320
expect_exit 2 "S3: dt_min above the automatic dt_max" "$VFB" check $F --set tfm2d.dt_min=0.01
expect_exit 2 "S3: --out ''" "$VFB" run models/closures/fig6g.scene --out ""
expect_exit 2 "S3: analyze --figure-frame beyond the frames" "$VFB" analyze "$TMP/a" --out "$TMP/a/an" --figure-frame 99
expect_stderr "--figure-frame 99: there are 5 frames" "S3: says how many frames"
expect_exit 2 "S3: tfm2d-figure --t0 nan" "$VFB" tfm2d-figure --out "$TMP/tf" --t0 nan "$TMP/a"
expect_stderr "--t0 'nan' is not a number" "S3: --t0 nan named"
nothing_written "S3: tfm2d-figure writes nothing" "$TMP/tf"
# -- S3: every subcommand checks its input before it creates --out
mkdir -p "$TMP/notarun"
s3_out() {
  local name=$1; shift
  rm -rf "$TMP/s3"
  expect_exit 2 "S3: $name exits 2" "$VFB" "$@"
  nothing_written "S3: $name creates no --out" "$TMP/s3"
}
s3_out "closures with a bad --set" closures models/closures/fig6g.scene --set friction.delta=abc --out "$TMP/s3"
s3_out "tradeoff --grid x" tradeoff models/column1d/vibrated-srivastava.scene --grid x --out "$TMP/s3"
s3_out "column1d-compare of a folder that is not a run" column1d-compare --out "$TMP/s3" "$TMP/notarun"
s3_out "tfm2d-figure of a folder without snapshots" tfm2d-figure --out "$TMP/s3" "$TMP/notarun"
s3_out "tfm2d-tradeoff --from nan" tfm2d-tradeoff --out "$TMP/s3" --from nan "$TMP/a" "$TMP/a"
s3_out "tfm2d-tradeoff of folders that are not runs" tfm2d-tradeoff --out "$TMP/s3" "$TMP/notarun" "$TMP/notarun"
s3_out "dem-figure of a folder without snapshots" dem-figure "$TMP/notarun" --out "$TMP/s3"
s3_out "dem-figure --from nan" dem-figure "$TMP/notarun" --from nan --out "$TMP/s3"
s3_out "export liggghts of a scene that is not dem" export liggghts models/closures/fig6g.scene --out "$TMP/s3"
s3_out "import liggghts of a folder that is not an export" import liggghts "$TMP/notarun" --out "$TMP/s3"
s3_out "analyze of a folder without snapshots" analyze "$TMP/notarun" --out "$TMP/s3"
s3_out "analyze --make-synthetic --pattern bogus" analyze --make-synthetic "$TMP/s3" --pattern bogus
# a failing run says "run failed" once (the write error of 4.)
n=$(grep -c "run failed" "$TMP/full/log.txt")
[ "$n" -eq 1 ] && ok "S3: 'run failed' said once" || bad "S3: run failed" "$n times"

finish
