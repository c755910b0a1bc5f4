#!/usr/bin/env bash
# Fuzzes the NetCDF loader: builds seed files from seeds/*.cdl (classic and netCDF-4, with
# ncgen) plus the real files in ../shared/data/ocean, then runs cargo-fuzz for SECONDS (default
# 60; real files from $OCEAN_DATA, default ../../shared/data/ocean). Needs a nightly toolchain and `cargo install cargo-fuzz`. Not part of CI.
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
corpus=corpus/load_netcdf
mkdir -p "$corpus"
for cdl in seeds/*.cdl; do
  name=$(basename "${cdl%.cdl}")
  ncgen -k classic -o "$corpus/$name.classic.nc" "$cdl"
  ncgen -k netCDF-4 -o "$corpus/$name.nc4.nc" "$cdl"
done
for f in "${OCEAN_DATA:-../../shared/data/ocean}"/*.nc; do
  [ -f "$f" ] && cp "$f" "$corpus/" || true
done
exec cargo +nightly fuzz run load_netcdf "$corpus" -- -max_total_time="$seconds" -max_len=600000 -rss_limit_mb=4096
