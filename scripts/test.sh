#!/usr/bin/env bash
# Installs what the tests need, runs the gates, then every test: Rust core, Python, the
# documentation site (warnings as errors, short tutorials), and the abi3 wheel installed
# into a fresh virtual environment, where `pendular demo --n 200` must run.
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
PENDULAR_DOCS_QUICK=1 bash scripts/build_docs.sh
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
maturin=(python3 -m maturin)
"${maturin[@]}" --version > /dev/null 2>&1 || maturin=(maturin)
"${maturin[@]}" build --release --quiet --out "$scratch/wheels"
wheel=$(ls "$scratch"/wheels/pendular-*-abi3-*.whl)
python3 -m venv "$scratch/venv"
"$scratch/venv/bin/python" -m pip install --quiet "$wheel"
if ! (cd "$scratch" && "$scratch/venv/bin/pendular" demo --n 200 > demo.txt 2>&1) ||
    ! grep -q "void ratio" "$scratch/demo.txt"; then
    cat "$scratch/demo.txt"
    exit 1
fi
echo "wheel: $(basename "$wheel") installed into a fresh venv; pendular demo --n 200 ran"
