#!/usr/bin/env bash
# tests/cli/expect.sh — run a command, require an exit code and a fixed string on stderr/stdout.
# usage: expect.sh EXPECTED_RC EXPECTED_TEXT -- COMMAND...
set -u
want_rc="$1"; want_text="$2"; shift 3
out="$("$@" 2>&1)"; rc=$?
if [ "$rc" != "$want_rc" ]; then
  printf 'exit code %s, expected %s\n--- output ---\n%s\n' "$rc" "$want_rc" "$out"; exit 1
fi
if ! grep -qF -- "$want_text" <<<"$out"; then
  printf 'output lacks: %s\n--- output ---\n%s\n' "$want_text" "$out"; exit 1
fi
printf '%s\n' "$out"
