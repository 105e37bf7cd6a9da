#!/usr/bin/env bash
# Runs every fuzz target in fuzz/ for SECONDS seconds each (default 60), from its seed corpus in
# fuzz/corpus/<target>/. New inputs go to a temporary folder, so the repository stays clean;
# a crash is saved under fuzz/artifacts/<target>/ and makes this script exit 1.
# Needs a nightly toolchain and cargo-fuzz: without nightly it prints "skipped: no nightly" and
# exits 0; without cargo-fuzz, "skipped: no cargo-fuzz (cargo install cargo-fuzz)".
set -euo pipefail
seconds="${1:-60}"
cd "$(dirname "$0")/.."
if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "skipped: no nightly"
    exit 0
fi
if ! cargo +nightly fuzz --help >/dev/null 2>&1; then
    echo "skipped: no cargo-fuzz (cargo install cargo-fuzz)"
    exit 0
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
status=0
for target in $(cargo +nightly fuzz list); do
    mkdir -p "$work/$target"
    echo "fuzz: $target for ${seconds}s"
    # -rss_limit_mb / -malloc_limit_mb: a reader that allocates from an unchecked count fails
    # here rather than passing on a big machine.
    if ! cargo +nightly fuzz run "$target" "$work/$target" "fuzz/corpus/$target" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -print_final_stats=1 2>"$work/$target.log"; then
        status=1
        echo "fuzz: $target FAILED (see fuzz/artifacts/$target/):"
        tail -n 30 "$work/$target.log"
    fi
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/$target.log" | sed "s/^/fuzz: $target: /" || true
done
exit $status
