# Helpers for the command-line tests (tests/*.sh), sourced by each script.
# Each check prints "ok - name" or "FAIL - name: detail"; finish() prints
# "N passed, N failed" (read by scripts/run-tests) and sets the exit status.
set -u
VFB=${VFB:-build/vfb}
BUILD=${BUILD:-build}
_pass=0; _fail=0
TMP=$(mktemp -d "${TMPDIR:-/tmp}/vfb-test.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

ok()   { _pass=$((_pass + 1)); echo "ok - $1"; }
bad()  { _fail=$((_fail + 1)); echo "FAIL - $1: $2"; }

# expect_exit CODE NAME CMD...: run CMD, check its exit status
expect_exit() {
  local want=$1 name=$2; shift 2
  "$@" > "$TMP/out" 2> "$TMP/err"; local rc=$?
  if [ "$rc" -eq "$want" ]; then ok "$name"; else bad "$name" "exit $rc, expected $want; stderr: $(head -c 300 "$TMP/err")"; fi
}
# expect_stderr REGEX NAME: the last command's stderr matches REGEX
expect_stderr() {
  if grep -Eq -- "$1" "$TMP/err"; then ok "$2"; else bad "$2" "stderr '$(head -c 300 "$TMP/err")' does not match /$1/"; fi
}
expect_stdout() {
  if grep -Eq -- "$1" "$TMP/out"; then ok "$2"; else bad "$2" "stdout does not match /$1/"; fi
}
# expect_lines N NAME: stderr has exactly N lines
expect_err_lines() {
  local n; n=$(wc -l < "$TMP/err")
  if [ "$n" -eq "$1" ]; then ok "$2"; else bad "$2" "stderr has $n lines, expected $1"; fi
}
# summary_value FILE KEY: print a summary.txt value
summary_value() { sed -n "s/^$2 = //p" "$1" | tail -1; }
finish() { echo "$_pass passed, $_fail failed"; [ "$_fail" -eq 0 ]; }
