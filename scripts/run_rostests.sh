#!/usr/bin/env bash
# Run every test/rostest/*.test with rostest; fail if any fails. Called by `make test`.
# The last lines it prints are a summary naming each failed test and the results file to read.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shopt -s nullglob
tests=("$ROOT"/test/rostest/*.test)
if [ ${#tests[@]} -eq 0 ]; then echo "rostest: no .test files yet"; exit 0; fi
failed=()
for t in "${tests[@]}"; do
  name="$(basename "$t")"
  echo "== rostest $name"
  start=$SECONDS
  if rostest mbcbf "$name"; then
    echo "== rostest $name: passed in $((SECONDS - start)) s"
  else
    echo "== rostest $name: FAILED after $((SECONDS - start)) s"
    failed+=("$name")
  fi
done
echo "== rostest summary: ${#tests[@]} files, ${#failed[@]} failed"
results="${ROS_HOME:-$HOME/.ros}/test_results/mbcbf"
for name in "${failed[@]}"; do
  xml="$results/rostest-test_rostest_${name%.test}.xml"
  echo "FAILED: $name (results: $xml)"
  # The failing test cases' messages, so that a log tail shows why.
  if [ -f "$xml" ]; then
    grep -o -E '<(failure|error)[^>]*message="[^"]{0,400}' "$xml" | head -5 || true
  fi
done
[ ${#failed[@]} -eq 0 ]
