#!/usr/bin/env bash
# Fuzzes the loaders and the C API's option structs with cargo-fuzz (libFuzzer + ASan).
#
#   fuzz/run.sh [SECONDS] [TARGET...]   # default: 60 s each for load_netcdf, load_policy, option_structs
#   fuzz/run.sh 60                      # CI-sized run: a minute each
#   fuzz/run.sh 600                     # the longer run: ten minutes each
#   FUZZ_CONCURRENT=1 fuzz/run.sh 600   # the targets at the same time (wall time SECONDS in all)
#   FUZZ_NETCDF=source fuzz/run.sh 60   # build libnetcdf/HDF5 here rather than link the project's
#
# Seeds: NetCDF files built from seeds/*.cdl (classic and netCDF-4, with ncgen) plus the real
# files in $OCEAN_DATA (default ../../shared/data/ocean); the shipped ONNX policy and the test
# fixtures for load_policy. Needs cargo-fuzz (`cargo install cargo-fuzz`); on a stable toolchain
# the nightly flags cargo-fuzz passes (-Zsanitizer) are enabled with RUSTC_BOOTSTRAP=1 (set here
# unless a nightly is the default). cargo-fuzz is installed (the pinned version below, from
# crates.io) when missing. Crashes land in fuzz/artifacts/TARGET/; each target ends with a line
# "TARGET: N executions in S s, K crash inputs" (K counts the files in artifacts/TARGET/ that this
# run added: crashes, timeouts, out-of-memory inputs).
set -euo pipefail
cd "$(dirname "$0")/.."
# The project's tools: the CMake >= 3.26 that building libnetcdf and HDF5 from source needs.
source scripts/env.sh
cd fuzz
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(load_netcdf load_policy option_structs)
cargo_fuzz_version=0.13.2
if ! cargo fuzz --version 2>/dev/null | grep -q "$cargo_fuzz_version"; then
  cargo install cargo-fuzz --version "$cargo_fuzz_version" --locked
fi
if ! rustc --version | grep -q nightly; then
  export RUSTC_BOOTSTRAP=1
fi
# libnetcdf 4.10.1 and HDF5 2.2.0: linked from the static libraries of the project's own release
# build (target/release/build/{netcdf-src,hdf5-metno-src}-*/out, made by its tests) when they are
# there, instead of compiling them once more here (HDF5 alone took over 50 min under load): the
# same sources and flags, uninstrumented either way (README.md). FUZZ_NETCDF=source builds them
# here (the fuzz crate's default feature `static-netcdf`).
build_flags=()
nc_out=$(ls -td ../target/release/build/netcdf-src-*/out 2>/dev/null | head -n 1 || true)
h5_out=$(ls -td ../target/release/build/hdf5-metno-src-*/out 2>/dev/null | head -n 1 || true)
if [ "${FUZZ_NETCDF:-auto}" != source ] && [ -f "$nc_out/lib/libnetcdf.a" ] && [ -f "$h5_out/lib/libhdf5_hl.a" ]; then
  prebuilt="$PWD/target/prebuilt"
  if ! cmp -s "$nc_out/lib/libnetcdf.a" "$prebuilt/netcdf/lib/libnetcdf.a" || ! cmp -s "$h5_out/lib/libhdf5.a" "$prebuilt/hdf5/lib/libhdf5.a"; then
    rm -rf "$prebuilt"
    mkdir -p "$prebuilt/netcdf" "$prebuilt/hdf5/bin"
    cp -r "$nc_out/include" "$nc_out/lib" "$prebuilt/netcdf/"
    cp -r "$h5_out/include" "$h5_out/lib" "$prebuilt/hdf5/"
    # hdf5-sys's build script checks the headers' version by loading a shared libhdf5: one for
    # that check only, in bin/ (the link takes lib/libhdf5.a, found first).
    cc -shared -o "$prebuilt/hdf5/bin/libhdf5.so" -Wl,--whole-archive "$prebuilt/hdf5/lib/libhdf5.a" -Wl,--no-whole-archive -lz -lm -ldl -lpthread
  fi
  export NETCDF_DIR="$prebuilt/netcdf" HDF5_DIR="$prebuilt/hdf5"
  build_flags=(--no-default-features)
  echo "libnetcdf/HDF5: linked from $nc_out and $h5_out"
fi
# libnetcdf's own leak on a failed open of a malformed netCDF-4 file is suppressed (see lsan.supp);
# every other leak still fails the run.
export LSAN_OPTIONS="suppressions=$PWD/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
mkdir -p corpus/load_netcdf corpus/load_policy corpus/option_structs
for cdl in seeds/*.cdl; do
  name=$(basename "${cdl%.cdl}")
  ncgen -k classic -o "corpus/load_netcdf/$name.classic.nc" "$cdl"
  ncgen -k netCDF-4 -o "corpus/load_netcdf/$name.nc4.nc" "$cdl"
done
for f in "${OCEAN_DATA:-../../shared/data/ocean}"/*.nc; do
  [ -f "$f" ] && cp "$f" corpus/load_netcdf/ || true
done
cp ../models/policy.onnx corpus/load_policy/ 2>/dev/null || true
find ../tests/data/policy_fixture -name '*.onnx' -exec cp {} corpus/load_policy/ \; 2>/dev/null || true
head -c 2048 /dev/zero > corpus/option_structs/zeros
fuzz_one() {
  local target=$1 before after runs took
  mkdir -p "artifacts/$target"
  before=$(ls "artifacts/$target" | wc -l)
  cargo fuzz run "${build_flags[@]}" "$target" "corpus/$target" -- -max_total_time="$seconds" -max_len=600000 -rss_limit_mb=4096 -timeout=60 \
    -print_final_stats=1 >"fuzz-$target.log" 2>&1 || true
  grep -E "SUMMARY|crash-|timeout-|oom-|leak-" "fuzz-$target.log" | head -n 20 || true
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "fuzz-$target.log" | tail -n 1)
  took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "fuzz-$target.log" | tail -n 1)
  after=$(ls "artifacts/$target" | wc -l)
  echo "$target: ${runs:-?} executions in ${took:-$seconds} s, $((after - before)) crash inputs"
}
# Build once, then fuzz: one target after the other, or all at once with FUZZ_CONCURRENT=1
# (each still gets its SECONDS of wall time; on a loaded machine fewer executions each).
cargo fuzz build "${build_flags[@]}" 2>&1 | tail -n 3
for target in "${targets[@]}"; do
  echo "== $target: $seconds s"
  if [ "${FUZZ_CONCURRENT:-0}" = 1 ]; then
    fuzz_one "$target" &
  else
    fuzz_one "$target"
  fi
done
wait
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
