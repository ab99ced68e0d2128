#!/usr/bin/env bash
# Every parameterised gtest case is named by its case and prints as text (issue 35):
#   tests/names/check.sh TEST_BINARY...
# fails, naming the binary and the line, when `--gtest_list_tests` shows a case named
# only by its index ("  Test/3") or a parameter printed as gtest's byte dump
# ("# GetParam() = 96-byte object <40-DA ...>"): a struct without a PrintTo, an
# INSTANTIATE_TEST_SUITE_P without a name generator.
set -euo pipefail
status=0
for bin in "$@"; do
  list=$("$bin" --gtest_list_tests)
  bad=$(printf '%s\n' "$list" | grep -E '^  [^ ]*/[0-9]+( |$)|-byte object <' || true)
  if [ -n "$bad" ]; then
    echo "$(basename "$bin"): unreadable case names or parameters:"
    printf '%s\n' "$bad" | sed 's/^/    /'
    status=1
  fi
done
[ "$status" = 0 ] && echo "test names: $# binaries, every parameterised case named and printable"
exit "$status"
