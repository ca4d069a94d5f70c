#!/usr/bin/env bash
# Particle-steps per second of the dry engine on dense packings, 1 and 2 threads.
# Usage: bash benchmarks/engine_bench.sh [N ...]   (default: 1000 10000)
# Not a timed test: results go to benchmarks/RESULTS.md by hand, with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
lscpu | head -20
uptime
if [ $# -eq 0 ]; then set -- 1000 10000; fi
cargo bench -p pendular-core --bench engine_bench -- "$@" --steps 2000 --threads 1,2
