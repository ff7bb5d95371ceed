#!/usr/bin/env bash
# Run every test/rostest/*.test with rostest; fail if any fails. Called by `make test`.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shopt -s nullglob
tests=("$ROOT"/test/rostest/*.test)
if [ ${#tests[@]} -eq 0 ]; then echo "rostest: no .test files yet"; exit 0; fi
fail=0
for t in "${tests[@]}"; do
  echo "== rostest $(basename "$t")"
  rostest mbcbf "$(basename "$t")" || { echo "FAILED: $t"; fail=1; }
done
exit $fail
