#!/usr/bin/env bash
# expect_exit.sh CODE COMMAND [ARGS...]: runs COMMAND and passes when its exit status is
# exactly CODE (docs/reliability.md#exit-codes); prints the status and the output otherwise.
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
