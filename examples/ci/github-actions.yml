# The golden-image suite split over four machines, for GitHub Actions.
# Copy to .github/workflows/golden.yml. Each shard renders its share of
# examples/scenes (scanline check --shard K/N: by scene file name, stable as
# scenes are added, the four together run every scene once) and uploads its
# HTML report and JUnit file; the JUnit files are shown as test results.
# tests/shard.rs runs the `scanline check` line below for every shard and
# checks that together they ran the whole suite, each scene once.
name: golden images

on:
  push:
  pull_request:

jobs:
  golden:
    name: golden shard ${{ matrix.shard }}/4
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
      - name: Build scanline
        run: cargo build --release --bin scanline
      - name: Check this shard's scenes against their goldens
        run: target/release/scanline check examples/scenes --golden tests/golden --shard ${{ matrix.shard }}/4 --junit junit/shard-${{ matrix.shard }}.xml --report report/shard-${{ matrix.shard }}
      - name: Upload the HTML report and the JUnit file
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: golden-shard-${{ matrix.shard }}
          path: |
            report/shard-${{ matrix.shard }}/
            junit/shard-${{ matrix.shard }}.xml
          if-no-files-found: warn
      - name: Show the JUnit file as test results
        if: always()
        uses: mikepenz/action-junit-report@v5
        with:
          report_paths: junit/shard-${{ matrix.shard }}.xml
          check_name: golden shard ${{ matrix.shard }}/4
