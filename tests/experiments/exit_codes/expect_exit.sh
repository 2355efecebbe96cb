#!/usr/bin/env bash
# expect_exit.sh [--fresh DIR]... CODE COMMAND [ARGS...]: runs COMMAND and passes when its
# exit status is exactly CODE (docs/reliability.md#exit-codes); prints the status and the
# output otherwise. Each --fresh DIR is removed first (an output directory a run resumes
# from, which a build tree of another commit may have left behind).
while [ "${1:-}" = "--fresh" ]; do
  rm -rf -- "$2"
  shift 2
done
expected=$1
shift
out=$("$@" 2>&1)
rc=$?
if [ "$rc" -ne "$expected" ]; then
  echo "expected exit status $expected, got $rc from: $*"
  echo "$out" | tail -n 40
  exit 1
fi
echo "exit status $rc as expected: $*"
echo "$out" | tail -n 5
