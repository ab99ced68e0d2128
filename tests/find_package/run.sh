#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds + runs the consumer.
set -euo pipefail
build_dir="$1"
src_dir="$(cd "$(dirname "$0")" && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" > /dev/null
cmake -S "$src_dir" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$tmp/build" -j 2 > /dev/null
"$tmp/build/consumer"
"$tmp/build/split_consumer"
# A consumer declared LANGUAGES CXX (issue 36): the package config enables what its
# dependencies need.
cmake -S "$src_dir/cxx_only" -B "$tmp/build_cxx" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$tmp/build_cxx" -j 2 > /dev/null
"$tmp/build_cxx/pde_consumer"
