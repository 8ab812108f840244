#!/usr/bin/env bash
# The CLI tests' one check, sourced by tests/cli/cli_test.sh and tests/detect/detect_cli_test.sh.
# expect CODE PATTERN -- command...: runs the command, checks its exit code and that its output
# (stderr or stdout) matches PATTERN (grep -E); counts into $passes / $failures, uses $TMP.
expect() {
  local code=$1 pattern=$2
  shift 3
  "$@" >"$TMP/stdout" 2>"$TMP/stderr"
  local got=$?
  if [[ $got -ne $code ]] || ! grep -qE -- "$pattern" "$TMP/stderr" "$TMP/stdout"; then
    echo "FAIL: $* -> exit $got (expected $code, output matching '$pattern'), output:"
    sed 's/^/    /' "$TMP/stderr" "$TMP/stdout" | head -5
    failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}
