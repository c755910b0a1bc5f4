"""Heap growth per NetCDF load: loads a file N times through the Python binding and prints the
resident set size before and after (after 30 warm-up loads), in bytes per load.

    OCEAN_NAV_LIB=target/release/deps/libocean_nav.so PYTHONPATH=bindings/python \
        .venv/bin/python scripts/netcdf-heap-growth.py ../shared/data/ocean/WCOFS_subset.nc 1500
"""

import gc
import sys

import ocean_nav as on


def rss_kb() -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS"):
                return int(line.split()[1])
    raise SystemExit("no VmRSS in /proc/self/status (Linux only)")


def main() -> None:
    path = sys.argv[1]
    loads = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    for _ in range(30):
        on.Field.load_netcdf(path)
        gc.collect()
    before = rss_kb()
    for _ in range(loads):
        on.Field.load_netcdf(path)
        gc.collect()
    after = rss_kb()
    print(f"{loads} loads: RSS {before} -> {after} kB, {(after - before) * 1024 / loads:.0f} bytes per load")


if __name__ == "__main__":
    main()
