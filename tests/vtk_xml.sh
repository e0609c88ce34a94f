#!/usr/bin/env bash
# Command-line tests of the VTK XML snapshots (output.format = vti, the
# default): a tfm2d run writes fields/NNNNN.vti, index.txt and fields.pvd; a
# reader other than vfb's (tests/vtk_xml.py: Python's standard library) finds
# every value of every field as the legacy run of the same scene prints it,
# the times of index.txt in the collection and in each TimeValue; a restart
# rebuilds the collection; vfb analyze and vfb tfm2d-figure read both formats
# alike (bubble statistics of a synthetic bed rewritten as .vti by the Python
# writer equal those of its legacy files);
# a dem run writes particles/NNNNN.vtp with particles.pvd that hold the
# final particles to the bit; a bad output key is refused.
source "$(dirname "$0")/lib.sh"

SC=models/tfm2d/settled.scene
SMALL=(--set grid.dx=0.004 --set domain.width=0.032 --set flow.u_over_umf=1.5
  --set tfm2d.average_from=0.05 --set run.t_end=0.1 --set output.interval=0.025)

expect_exit 0 "tfm2d run, default format" "$VFB" run "$SC" "${SMALL[@]}" --out "$TMP/x" --quiet
expect_exit 0 "tfm2d run, vtk-legacy" "$VFB" run "$SC" "${SMALL[@]}" --set output.format=vtk-legacy \
  --out "$TMP/l" --quiet
expect_exit 0 "tfm2d run, vti uncompressed" "$VFB" run "$SC" "${SMALL[@]}" --set output.compression=none \
  --out "$TMP/u" --quiet
expect_exit 0 "tfm2d run, vti zlib" "$VFB" run "$SC" "${SMALL[@]}" --set output.compression=zlib \
  --out "$TMP/z" --quiet
expect_exit 0 "tfm2d run, vti float32" "$VFB" run "$SC" "${SMALL[@]}" --set output.precision=float32 \
  --out "$TMP/f" --quiet
[ -f "$TMP/x/fields/00004.vti" ] && [ -f "$TMP/x/fields/fields.pvd" ] && ok "five .vti and fields.pvd" \
  || bad "vti files" "$(ls "$TMP/x/fields")"
[ -f "$TMP/l/fields/00004.vtk" ] && [ ! -e "$TMP/l/fields/fields.pvd" ] && ok "legacy: .vtk, no .pvd" \
  || bad "legacy files" "$(ls "$TMP/l/fields")"
if cmp -s "$TMP/x/timeseries.dat" "$TMP/l/timeseries.dat"; then ok "the format does not change the run"
else bad "format changes the run" "timeseries.dat differ"; fi
bx=$(cat "$TMP/x/fields/"*.vti | wc -c); bl=$(cat "$TMP/l/fields/"*.vtk | wc -c)
bu=$(cat "$TMP/u/fields/"*.vti | wc -c); bf=$(cat "$TMP/f/fields/"*.vti | wc -c)
# raw Float64 of 8 fields x 8 x 40 cells x 5 snapshots = 102400 bytes
if [ "$bx" -lt "$bu" ] && [ "$bu" -lt "$bl" ] && [ "$bu" -gt 102400 ] && [ "$bu" -lt 110000 ]; then
  ok "bytes: compressed $bx < uncompressed $bu < legacy $bl"
else bad "bytes" "compressed $bx, uncompressed $bu, legacy $bl"; fi
if [ "$bf" -lt "$bx" ]; then ok "float32 $bf < float64 $bx bytes"; else bad "float32 bytes" "$bf vs $bx"; fi

# a reader that is not ours
if command -v python3 > /dev/null; then
  for r in x u z; do
    if python3 tests/vtk_xml.py fields "$TMP/$r" "$TMP/l" > "$TMP/py.out" 2>&1; then
      ok "Python stdlib reads run $r: $(grep -c '^ok' "$TMP/py.out") checks"
    else bad "Python stdlib reads run $r" "$(grep -v '^ok' "$TMP/py.out" | head -5)"; fi
  done
else
  echo "skip - python3 is not installed: the stdlib reader of tests/vtk_xml.py did not run"
fi

# VTK's own XML readers (ParaView's), where python3-vtk9 is installed (not a dependency)
VPY=$(for p in python3 /usr/bin/python3; do "$p" -c "import vtkmodules.vtkIOXML" 2> /dev/null && { echo "$p"; break; }; done)
if [ -n "$VPY" ]; then
  if "$VPY" - "$TMP/x/fields/00004.vti" "$TMP/l/fields/00004.vtk" > "$TMP/vtk.out" 2>&1 <<'EOP'
import sys
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.vtkIOLegacy import vtkStructuredPointsReader
r = vtkXMLImageDataReader(); r.SetFileName(sys.argv[1]); r.Update(); a = r.GetOutput()
l = vtkStructuredPointsReader(); l.ReadAllScalarsOn(); l.SetFileName(sys.argv[2]); l.Update(); b = l.GetOutput()
assert a.GetDimensions() == b.GetDimensions() and a.GetNumberOfCells() == 320, a.GetDimensions()
assert abs(a.GetFieldData().GetArray("TimeValue").GetValue(0) - 0.1) < 1e-12
n = a.GetCellData().GetNumberOfArrays()
assert n == 8, n
for k in range(n):
    x = a.GetCellData().GetArray(k); y = b.GetCellData().GetArray(x.GetName())
    for i in range(x.GetNumberOfTuples()):
        assert abs(x.GetValue(i) - y.GetValue(i)) <= 5e-9 * abs(y.GetValue(i)), (x.GetName(), i)
print("ok", n, "fields")
EOP
  then ok "VTK's XML reader reads the .vti as the legacy file"; else bad "VTK's XML reader" "$(tail -3 "$TMP/vtk.out")"; fi
else
  echo "skip - python3-vtk9 is not installed: VTK's own reader did not run (tests/vtk_xml.py did)"
fi

# restart: the collection is rebuilt from the kept snapshots and goes on
expect_exit 0 "run to 0.05 s" "$VFB" run "$SC" "${SMALL[@]}" --set run.t_end=0.05 \
  --set run.checkpoint_interval=0.05 --out "$TMP/r" --quiet
expect_exit 0 "restart to 0.1 s" "$VFB" run "$SC" "${SMALL[@]}" --set run.checkpoint_interval=0.05 \
  --restart "$TMP/r" --quiet
pvd_of() { sed -n 's/.*timestep="\([^"]*\)".*file="\([^"]*\)".*/\2 \1/p' "$1"; }
if [ "$(pvd_of "$TMP/r/fields/fields.pvd")" = "$(grep -v '^#' "$TMP/r/fields/index.txt")" ] &&
   [ "$(grep -vc '^#' "$TMP/r/fields/index.txt")" -eq 5 ]; then ok "restarted collection = index (5)"
else bad "restarted collection" "$(cat "$TMP/r/fields/fields.pvd")"; fi

# vfb analyze and the figure command read both formats alike
expect_exit 0 "analyze the vti run" "$VFB" analyze "$TMP/x" --frequency 5 --out "$TMP/ax"
expect_exit 0 "analyze the legacy run" "$VFB" analyze "$TMP/l" --frequency 5 --out "$TMP/al"
# the same keys; the same values to 1e-6 relative plus 1e-6 in the key's
# unit (the legacy file holds 9 digits: a statistic of differences of them,
# as the roughness of a flat surface, 6e-4 mm, may differ in its last digit)
same_stats() {
  paste -d'|' <(grep -v -e wall_s -e '^source' "$1") <(grep -v -e wall_s -e '^source' "$2") |
    awk -F'|' '{ split($1, a, " = "); split($2, b, " = ");
      if (a[1] != b[1]) exit 1
      if (a[2] == b[2]) next
      if (a[2] + 0 == a[2] && b[2] + 0 == b[2]) {
        d = a[2] - b[2]; m = (a[2] < 0 ? -a[2] : a[2]); if (d < 0) d = -d
        if (d <= 1e-6 * m + 1e-6) next }
      exit 1 }'
}
if same_stats "$TMP/ax/summary.txt" "$TMP/al/summary.txt"; then
  ok "analyze: the same statistics from either format"
else bad "analyze" "$(diff "$TMP/ax/summary.txt" "$TMP/al/summary.txt" | head -6)"; fi
cp -r "$TMP/x" "$TMP/n" && rm "$TMP/n/fields/index.txt"
expect_exit 0 "analyze a vti run without index.txt" "$VFB" analyze "$TMP/n" --frequency 5 --out "$TMP/an"
if diff <(grep -v -e wall_s -e '^source' "$TMP/ax/summary.txt") \
        <(grep -v -e wall_s -e '^source' "$TMP/an/summary.txt") > /dev/null; then
  ok "analyze: the same statistics from fields/*.vti alone"
else bad "analyze without index" "$(diff "$TMP/ax/summary.txt" "$TMP/an/summary.txt" | head -6)"; fi
# bubbles: a synthetic lattice bed (legacy), rewritten as .vti by the Python writer
expect_exit 0 "synthetic bed" "$VFB" analyze --make-synthetic "$TMP/s"
expect_exit 0 "analyze it (legacy)" "$VFB" analyze "$TMP/s" --out "$TMP/sa"
if command -v python3 > /dev/null; then
  cp -r "$TMP/s" "$TMP/sv"
  if python3 tests/vtk_xml.py tovti "$TMP/sv" > "$TMP/py.out" 2>&1 && rm "$TMP/sv/fields/"*.vtk; then
    ok "Python stdlib writes .vti"
  else bad "Python writes .vti" "$(head -5 "$TMP/py.out")"; fi
  expect_exit 0 "analyze the Python-written .vti" "$VFB" analyze "$TMP/sv" --out "$TMP/sva"
  db=$(summary_value "$TMP/sa/summary.txt" d_b_mm)
  if awk -v d="$db" 'BEGIN { exit !(d > 7 && d < 9) }' &&
     diff <(grep -v -e wall_s -e '^source' "$TMP/sa/summary.txt") \
          <(grep -v -e wall_s -e '^source' "$TMP/sva/summary.txt") > /dev/null; then
    ok "the same bubble statistics from either file (D_b = $db mm)"
  else bad "bubble statistics" "$(diff "$TMP/sa/summary.txt" "$TMP/sva/summary.txt" | head -6)"; fi
fi
expect_exit 0 "tfm2d-figure from vti" "$VFB" tfm2d-figure --out "$TMP/fx" --t0 0 --period 0.1 "$TMP/x"
expect_exit 0 "tfm2d-figure from legacy" "$VFB" tfm2d-figure --out "$TMP/fl" --t0 0 --period 0.1 "$TMP/l"
same=1
for d in "$TMP/fx/"*.dat; do
  cmp -s <(tail -n +2 "$d") <(tail -n +2 "$TMP/fl/$(basename "$d")") || same=0
done
[ "$same" = 1 ] && ok "tfm2d-figure: the same tables" || bad "tfm2d-figure" "tables differ"

# dem: particles as .vtp with a collection; fields as .vti
expect_exit 0 "dem settle (small)" "$VFB" run models/dem/settle.scene --out "$TMP/d" \
  --set dem.particles=300 --set domain.width=0.0025 --set run.t_end=0.02 --set dem.average_window=0.01 \
  --set output.interval=0.005 --set dem.threads=1
[ -f "$TMP/d/particles/00004.vtp" ] && [ -f "$TMP/d/particles/particles.pvd" ] && \
  [ -f "$TMP/d/fields/00004.vti" ] && ok "dem: .vtp, particles.pvd, .vti" || bad "dem files" "$(ls "$TMP/d/particles")"
if command -v python3 > /dev/null; then
  if python3 tests/vtk_xml.py particles "$TMP/d" > "$TMP/py.out" 2>&1; then
    ok "Python stdlib reads the particles: $(grep -c '^ok' "$TMP/py.out") checks"
  else bad "Python stdlib reads the particles" "$(grep -v '^ok' "$TMP/py.out" | head -5)"; fi
fi
if [ -n "$VPY" ]; then
  if "$VPY" -c "
import sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
r = vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]); r.Update(); p = r.GetOutput()
assert p.GetNumberOfPoints() == 300 and p.GetNumberOfVerts() == 300, p.GetNumberOfPoints()
assert p.GetPointData().GetArray('force_over_weight') and p.GetPointData().GetArray('velocity').GetNumberOfComponents() == 3
" "$TMP/d/particles/00004.vtp" > "$TMP/vtk.out" 2>&1; then ok "VTK's XML reader reads the .vtp (300 beads)"
  else bad "VTK's .vtp reader" "$(tail -3 "$TMP/vtk.out")"; fi
fi
expect_exit 0 "dem-figure reads .vtp" "$VFB" dem-figure "$TMP/d" --out "$TMP/df"

# bad keys: exit 2, one line
expect_exit 2 "output.format = hdf5 refused" "$VFB" run "$SC" "${SMALL[@]}" --set output.format=hdf5 --out "$TMP/bad"
expect_stderr "output.format.*allowed: vti\|vtk-legacy|--set:.*allowed" "the message names the choices"
expect_exit 2 "output.compression = lzma refused" "$VFB" run "$SC" "${SMALL[@]}" --set output.compression=lzma --out "$TMP/bad"
[ ! -e "$TMP/bad" ] && ok "nothing written" || bad "nothing written" "$(ls "$TMP/bad")"
finish
