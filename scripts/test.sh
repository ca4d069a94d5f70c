#!/usr/bin/env bash
# Installs what the tests need and runs every test: Rust core, then Python.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet '.[test]'
cargo test --release -p pendular-core
python3 -m pytest -q
