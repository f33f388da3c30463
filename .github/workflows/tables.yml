# Build every bearing's calibration table the way a plant would: a matrix of bearing
# definitions x shards, one job per shard, then one merge job per bearing that assembles the
# table, uploads it as an artifact and fails if the committed table differs from the fresh
# build (or is missing: download the artifact `table-<name>` and commit it as
# tables/<name>.tbl). Every command is scripts/tables.sh, which .ci/run calls too.
name: tables

on:
  push:
    paths: &table-inputs
      - "tables/**"
      - "table-gen/**"
      - "estimator-core/**"
      - "scripts/tables.sh"
      - ".github/workflows/tables.yml"
      - "Cargo.toml"
      - "Cargo.lock"
      - "rust-toolchain.toml"
  pull_request:
    paths: *table-inputs
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: tables-${{ github.ref }}
  cancel-in-progress: true

env:
  CARGO_TERM_COLOR: always

jobs:
  bearings:
    name: list bearing definitions
    runs-on: ubuntu-latest
    outputs:
      definitions: ${{ steps.list.outputs.definitions }}
    steps:
      - uses: actions/checkout@v6
      - id: list
        run: echo "definitions=$(scripts/tables.sh list)" >> "$GITHUB_OUTPUT"

  shard:
    name: ${{ matrix.definition }} shard ${{ matrix.shard }}/${{ matrix.shards }}
    needs: bearings
    runs-on: ubuntu-latest
    timeout-minutes: 30
    strategy:
      fail-fast: false
      matrix:
        definition: ${{ fromJSON(needs.bearings.outputs.definitions) }}
        shard: [1, 2, 3, 4]
        shards: [4]
    env:
      DEF: ${{ matrix.definition }}
      SHARD: ${{ matrix.shard }}
      SHARDS: ${{ matrix.shards }}
    steps:
      - uses: actions/checkout@v6
      - uses: actions/cache@v5
        with:
          path: |
            ~/.cargo/registry
            ~/.cargo/git
            target
          key: tables-${{ runner.os }}-${{ hashFiles('rust-toolchain.toml', 'Cargo.lock') }}
      - name: build the shard (the toolchain comes from rust-toolchain.toml)
        run: scripts/tables.sh build-shard "$DEF" "$SHARD" "$SHARDS" out
      - id: bearing
        run: echo "name=$(scripts/tables.sh name "$DEF")" >> "$GITHUB_OUTPUT"
      - uses: actions/upload-artifact@v6
        with:
          name: shard-${{ steps.bearing.outputs.name }}-${{ matrix.shard }}-of-${{ matrix.shards }}
          path: out/
          if-no-files-found: error
          retention-days: 7

  merge:
    name: ${{ matrix.definition }} merge and compare
    needs: [bearings, shard]
    runs-on: ubuntu-latest
    timeout-minutes: 30
    strategy:
      fail-fast: false
      matrix:
        definition: ${{ fromJSON(needs.bearings.outputs.definitions) }}
    env:
      DEF: ${{ matrix.definition }}
    steps:
      - uses: actions/checkout@v6
      - uses: actions/cache@v5
        with:
          path: |
            ~/.cargo/registry
            ~/.cargo/git
            target
          key: tables-${{ runner.os }}-${{ hashFiles('rust-toolchain.toml', 'Cargo.lock') }}
      - id: bearing
        run: echo "name=$(scripts/tables.sh name "$DEF")" >> "$GITHUB_OUTPUT"
      - uses: actions/download-artifact@v7
        with:
          pattern: shard-${{ steps.bearing.outputs.name }}-*
          path: shards
          merge-multiple: true
      - name: merge the shards
        env:
          NAME: ${{ steps.bearing.outputs.name }}
        run: scripts/tables.sh merge "$DEF" "out/$NAME.tbl" shards/"$NAME".shard-*
      - uses: actions/upload-artifact@v6
        with:
          name: table-${{ steps.bearing.outputs.name }}
          path: out/${{ steps.bearing.outputs.name }}.tbl
          if-no-files-found: error
      - name: the committed table equals the fresh build
        env:
          NAME: ${{ steps.bearing.outputs.name }}
        run: scripts/tables.sh compare "$DEF" "out/$NAME.tbl"
