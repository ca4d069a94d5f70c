#!/usr/bin/env bash
# Installs what the tests need, runs the gates, then every test: Rust core, then Python.
# Gates: rustfmt (width in rustfmt.toml), clippy and rustdoc with warnings denied, ruff
# (lint and format, configured in pyproject.toml), mypy on the package (pyproject.toml),
# mypy --strict on the README's examples, stubtest of _core.pyi against the built module.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet '.[test]'
cargo fmt --all --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --quiet
python3 -m ruff check .
python3 -m ruff format --check .
python3 -m mypy
python3 scripts/check_readme_examples.py
python3 -m mypy.stubtest pendular._core
cargo test --release -p pendular-core
python3 -m pytest -q
