#!/usr/bin/env bash
# Regenerates docs/errors.md from the messages the readers really print (tests/test_errors.cpp).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
ninja -C "$build" test_errors
tmp=$(mktemp "$root/docs/.errors.md.XXXXXX")
MASKCTL_ERRORS_DOC="$tmp" "$build/tests/test_errors" --gtest_brief=1
mv "$tmp" "$root/docs/errors.md"
echo "wrote docs/errors.md ($(grep -c '^| [^-r]' "$root/docs/errors.md") cases)"
