#!/usr/bin/env bash
# The web step of .ci/run: builds the playground (web/build.sh), lints the
# web crate, and runs its tests: natively (every example scene through the
# page's code path against its golden) and in headless Chromium (the built
# page's digests, the located error, the screenshot). Where the wasm32
# target or wasm-bindgen-cli cannot be had it says so in one line and exits
# 0; without chromium the browser tests say they are skipped.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

export CARGO_TARGET_DIR="$root/target/web-build"
start=$(date +%s)

set +e
bash web/build.sh
rc=$?
set -e
if [ "$rc" = 3 ]; then
  echo "web: skipped (no wasm32-unknown-unknown target or wasm-bindgen-cli; see the line above)"
  exit 0
elif [ "$rc" != 0 ]; then
  echo "web: web/build.sh failed ($rc)" >&2
  exit "$rc"
fi

cargo fmt --check --manifest-path web/Cargo.toml
cargo clippy --quiet --manifest-path web/Cargo.toml --all-targets -- -D warnings
if command -v chromium >/dev/null 2>&1 || [ -n "${SCANLINE_CHROMIUM:-}" ]; then
  export SCANLINE_WEB_REQUIRED=1
else
  echo "web: no chromium on the PATH: the browser tests are skipped"
fi
cargo test --quiet --manifest-path web/Cargo.toml
echo "web: done in $(( $(date +%s) - start )) s"
