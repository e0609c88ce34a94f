# The fuzz target of the readers (tests/fuzz/fuzz_readers.c), a fixed number
# of inputs, in `make SAN=1 test` (BUILD=build-san) only: builds
# build-fuzz/fuzz_readers (clang libFuzzer, ASan + UBSan) if needed, makes
# the seed corpus (every scene of models/, a snapshot and a checkpoint of a
# small tfm2d run) and runs FUZZ_RUNS inputs (default 10000) from it.
# `tests/fuzz.sh --corpus-only` only makes the corpus (for `make fuzz`).
. tests/lib.sh
FB=build-fuzz
corpus() {
  mkdir -p "$FB/corpus"
  for s in models/*/*.scene; do
    { printf '\000'; cat "$s"; } > "$FB/corpus/scene-$(basename "$(dirname "$s")")-$(basename "$s")"
  done
  local v=${VFB:-build/vfb}
  [ -x "$v" ] || v=build/vfb
  if [ -x "$v" ] && [ ! -e "$FB/corpus/ckpt" ]; then
    "$v" run models/tfm2d/settled.scene --set grid.dx=0.004 --set domain.width=0.032 --set flow.u_mf_model=wen_yu \
      --set flow.u_over_umf=1.5 --set run.t_end=0.004 --set output.interval=0.004 --out "$TMP/seed" --quiet \
      > /dev/null 2>&1
    { printf '\001'; cat "$TMP/seed/fields/00001.vtk"; } > "$FB/corpus/vtk" 2> /dev/null
    { printf '\002'; cat "$TMP/seed/checkpoint.bin"; } > "$FB/corpus/ckpt" 2> /dev/null
    { printf '\003'; cat "$TMP/seed/checkpoint.bin"; } > "$FB/corpus/ckpt-mend" 2> /dev/null
  fi
}
if [ "${1:-}" = --corpus-only ]; then corpus; exit 0; fi
if [ "$BUILD" != build-san ]; then echo "fuzzing runs in make SAN=1 test"; finish; exit; fi
if ! command -v clang > /dev/null; then bad "fuzz target" "clang is not installed (scripts/install-deps)"; finish; exit; fi
make --no-print-directory fuzz-build > "$TMP/build.log" 2>&1 && ok "fuzz target builds" \
  || { bad "fuzz target builds" "$(tail -5 "$TMP/build.log")"; finish; exit; }
corpus
mkdir -p "$TMP/work"
(cd "$TMP/work" && ASAN_OPTIONS=detect_leaks=1 "$OLDPWD/$FB/fuzz_readers" -runs="${FUZZ_RUNS:-10000}" -seed=1 \
  -max_len=200000 "$OLDPWD/$FB/corpus" > "$TMP/fuzz.log" 2>&1); rc=$?
[ $rc -eq 0 ] && ok "fuzz: ${FUZZ_RUNS:-10000} inputs without a crash, leak or sanitizer report" \
  || bad "fuzz" "exit $rc: $(grep -E 'ERROR|SUMMARY|crash' "$TMP/fuzz.log" | head -5)"
finish
