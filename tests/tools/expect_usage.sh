#!/bin/sh
# expect_usage.sh COMMAND MESSAGE QLOSS ARGS...: runs `QLOSS COMMAND ARGS...` and passes when it exits
# with code 2 after printing a one-line error "qloss: COMMAND: ..." that contains MESSAGE (a fixed
# string), followed by the command's usage line.
cmd=$1 message=$2 qloss=$3
shift 3
out=$("$qloss" "$cmd" "$@" 2>&1)
code=$?
printf '%s\n' "$out"
[ "$code" -eq 2 ] || { echo "FAIL: exit code $code, expected 2"; exit 1; }
first=$(printf '%s\n' "$out" | sed -n 1p)
second=$(printf '%s\n' "$out" | sed -n 2p)
case $first in
  "qloss: $cmd: "*"$message"*) ;;
  *) echo "FAIL: the first line should be 'qloss: $cmd: ...$message...'"; exit 1 ;;
esac
case $second in
  "usage: qloss $cmd"*) ;;
  *) echo "FAIL: the second line should be the usage line"; exit 1 ;;
esac
