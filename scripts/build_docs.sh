#!/usr/bin/env bash
# Builds the documentation site into docs/_build/html, warnings as errors: the Rust
# core's rustdoc (copied under rust/), then Sphinx (the tutorials run during the build).
# PENDULAR_DOCS_QUICK=1 shortens the long tutorials. Open docs/_build/html/index.html.
set -euo pipefail
cd "$(dirname "$0")/.."
# Units in brackets ("[m]", "[Pa]") are the house style of doc comments, not links.
RUSTDOCFLAGS="-D warnings -A rustdoc::broken_intra_doc_links" cargo doc --quiet -p pendular-core --no-deps
rm -rf docs/_rustdoc docs/tutorials
mkdir -p docs/_rustdoc
cp -r target/doc docs/_rustdoc/rust
python3 -m sphinx -W --keep-going -q -b html docs docs/_build/html
echo "docs: $(pwd)/docs/_build/html/index.html"
