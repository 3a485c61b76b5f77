#!/usr/bin/env bash
# Runs every test of the project on a fresh machine: formatting, lints, the docs, the Rust
# tests and examples, then the Python binding built into a virtual environment (.venv) and its
# pytest suite (with the Python examples).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings

echo "== cargo doc (broken links and bad markup fail)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --quiet

echo "== cargo test"
cargo test --workspace --locked

echo "== the Rust examples (each exits non-zero if what it shows does not hold)"
for example in crates/ur5-core/examples/*.rs; do
    cargo run --quiet --locked -p ur5-core --example "$(basename "$example" .rs)"
done

echo "== Python: build the binding into .venv and run pytest"
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.9.4,<2" numpy pytest mypy mcap mcap-protobuf-support hypothesis "dask[distributed]"
# Build in the shared target directory so the Rust crates compiled above are reused.
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}" .venv/bin/python -m pip install --quiet --force-reinstall --no-deps --no-build-isolation ./crates/ur5-py
# The sweep tests compare ur5.sweep with `ur5 sweep --json` of the program cargo test built.
UR5_CLI="${CARGO_TARGET_DIR:-$PWD/target}/debug/ur5" .venv/bin/python -m pytest
