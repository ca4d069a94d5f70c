#!/usr/bin/env bash
# Cost of the constant-volume bridge solver and of the volume table's lookup (issue 10,
# section 1): CPU times from the Rust bench, then instruction counts from callgrind
# (the honest measure on a shared machine). Results: benchmarks/RESULTS.md, section
# "Constant-volume bridges". Usage: benchmarks/volume_solve_bench.sh [N cold solves, 60]
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-60}"
echo "# $(date -u +%FT%TZ) $(uptime)"
cargo bench -q -p pendular-core --bench volume_bench
bin=$(cargo bench -q -p pendular-core --bench volume_bench --no-run --message-format=json |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("executable") and m.get("target", {}).get("name") == "volume_bench":
        print(m["executable"])')
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() { # count FUNCTION ARGS...: instructions inside FUNCTION (callgrind)
    local f="$1"
    shift
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" --toggle-collect="*$f*" \
        "$bin" "$@" 2>"$tmp/err" | tail -1
    grep -o 'Collected : [0-9]*' "$tmp/err" | awk '{print $3}'
}
cold=$(count cold_solves --cold-only "$n")
echo "callgrind: $(echo "$cold" | head -1)"
echo "callgrind: $(echo "$cold" | tail -1) instructions in $n cold solves = $(( $(echo "$cold" | tail -1) / n )) per solve"
look=$(count lookups --lookup-only)
echo "callgrind: $(echo "$look" | head -1)"
echo "callgrind: $(echo "$look" | tail -1) instructions in 4000 lookups = $(( $(echo "$look" | tail -1) / 4000 )) per lookup"
