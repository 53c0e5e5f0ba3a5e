# Helpers for the CLI tests. Usage: source lib.sh GIV_BINARY WORK_DIR
set -euo pipefail
GIV=$(realpath "$1")
WORK=$2
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK"
failures=0

# expect STATUS PATTERN -- command...: the command exits with STATUS and its stderr+stdout contains
# PATTERN (grep -E, case-insensitive).
expect() {
  local want=$1 pattern=$2
  shift 3
  local out rc=0
  out=$("$@" 2>&1) || rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL: '$*' exited $rc, expected $want. Output:"
    echo "$out" | head -20
    failures=$((failures + 1))
  elif [ -n "$pattern" ] && ! grep -qiE -- "$pattern" <<<"$out"; then
    echo "FAIL: '$*' exited $rc as expected but its output lacks /$pattern/. Output:"
    echo "$out" | head -20
    failures=$((failures + 1))
  else
    echo "ok: [$rc] $*"
  fi
}

finish() {
  if [ "$failures" -ne 0 ]; then
    echo "$failures check(s) failed"
    exit 1
  fi
  echo "all checks passed"
}
