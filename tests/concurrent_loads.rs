//! NetCDF loads from many host threads at once: libnetcdf and HDF5 are not thread-safe as built
//! here, so every call into them holds one process-wide lock (the `netcdf` crate's, which the
//! library's own HDF5 call shares). Eight threads load the real netCDF-4/HDF5 files, damaged
//! copies of them and files another process is writing, all released at the same moment; every
//! load must give exactly what a load on one thread gives, every damaged file an error.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Barrier};

use ocean_nav::fields::{load_netcdf, CurrentField, GriddedField, NetcdfOptions};
use ocean_nav::geo::LatLonBox;

const THREADS: usize = 8;
const ROUNDS: usize = 2;

fn ocean_data(name: &str) -> PathBuf {
    let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ocean").join(name);
    if beside.exists() {
        beside
    } else {
        PathBuf::from("/work/shared/data/ocean").join(name)
    }
}

/// The options of file `k`: WCOFS whole; the global CMEMS month in the Gulf Stream's box (one
/// local plane covers at most 2000 km).
fn options(k: usize) -> NetcdfOptions {
    let area = (k == 1).then_some(LatLonBox { south_deg: 33.0, north_deg: 41.0, west_deg: -72.0, east_deg: -52.0 });
    NetcdfOptions { area, ..NetcdfOptions::default() }
}

/// A directory of this test process's own, one per test (each removes its own at the end).
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ocean-nav-concurrent-loads-{}", std::process::id())).join(test);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A netCDF-4 copy of `original` written by ncdump | ncgen (another process, its own libnetcdf
/// and HDF5; ncdump's decimal text rounds some values, so copies are compared with a copy).
fn ncgen_copy(original: &Path, copy: &Path) {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("ncdump {} | ncgen -k netCDF-4 -o {}", original.display(), copy.display()))
        .output()
        .expect("ncdump/ncgen (netcdf-bin)");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Every node's class and velocity at every step, and the grid and times: equal or not.
fn same(a: &GriddedField, b: &GriddedField) -> bool {
    if a.grid() != b.grid() || a.times_s() != b.times_s() || a.start_unix_s() != b.start_unix_s() {
        return false;
    }
    let g = a.grid();
    (0..a.time_steps()).all(|k| {
        (0..g.ny).all(|j| {
            (0..g.nx).all(|i| {
                a.node_class(i, j) == b.node_class(i, j)
                    && a.node_velocity_mps(k, i, j).map(|v| v.map(f64::to_bits))
                        == b.node_velocity_mps(k, i, j).map(|v| v.map(f64::to_bits))
            })
        })
    })
}

/// A copy of `original` with bits flipped in its first 64 kB (the NetCDF/HDF5 metadata) that
/// no longer loads: the error paths run under load too.
fn damaged(original: &[u8], seed: u64, path: &Path) {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut bytes = original.to_vec();
    // Superblock and root group destroyed: HDF5 must fail to open it, whatever else is hit.
    for b in &mut bytes[..512] {
        *b = !*b;
    }
    bytes[..4].copy_from_slice(b"\x89HDF");
    for _ in 0..32 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let at = (state as usize) % bytes.len().min(65_536);
        bytes[at] ^= 1 << (state % 8);
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn loads_from_eight_threads_at_once_equal_a_single_threaded_load() {
    let files = [ocean_data("WCOFS_subset.nc"), ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc")];
    let reference: Vec<GriddedField> = files.iter().enumerate().map(|(k, f)| load_netcdf(f, &options(k)).unwrap()).collect();
    let originals: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    let dir = scratch("eight_threads");
    ncgen_copy(&files[0], &dir.join("copy.nc"));
    let copy_reference = Arc::new(load_netcdf(dir.join("copy.nc"), &options(0)).unwrap());
    let reference = Arc::new(reference);
    let originals = Arc::new(originals);
    let files = Arc::new(files);
    let start = Arc::new(Barrier::new(THREADS));
    let workers: Vec<_> = (0..THREADS)
        .map(|t| {
            let (reference, copy_reference, originals, files, start, dir) =
                (reference.clone(), copy_reference.clone(), originals.clone(), files.clone(), start.clone(), dir.clone());
            std::thread::spawn(move || {
                start.wait();
                let mut failures = Vec::new();
                for round in 0..ROUNDS {
                    for k in 0..files.len() {
                        let which = (k + t + round) % files.len();
                        match load_netcdf(&files[which], &options(which)) {
                            Ok(field) if same(&field, &reference[which]) => {}
                            Ok(_) => failures.push(format!("thread {t} round {round}: {} loaded differently", files[which].display())),
                            Err(e) => failures.push(format!("thread {t} round {round}: {}: {e}", files[which].display())),
                        }
                        let bad = dir.join(format!("damaged_{t}_{round}_{k}.nc"));
                        damaged(&originals[k], (t * 100 + round * 10 + k) as u64 + 1, &bad);
                        if load_netcdf(&bad, &options(k)).is_ok() {
                            failures.push(format!("thread {t}: the damaged {} loaded", bad.display()));
                        }
                        // A file another process writes while the other threads read: a copy
                        // through ncgen's netCDF-4 writer (its own libnetcdf and HDF5).
                        if k == 0 && round == 0 {
                            let copy = dir.join(format!("copy_{t}.nc"));
                            ncgen_copy(&files[0], &copy);
                            match load_netcdf(&copy, &options(0)) {
                                Ok(field) if same(&field, &copy_reference) => {}
                                Ok(_) => failures.push(format!("thread {t}: the ncgen copy loaded differently")),
                                Err(e) => failures.push(format!("thread {t}: the ncgen copy: {e}")),
                            }
                        }
                    }
                }
                failures
            })
        })
        .collect();
    let failures: Vec<String> = workers.into_iter().flat_map(|w| w.join().expect("a loading thread panicked")).collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{} of {} loads went wrong:\n{}", failures.len(), THREADS * ROUNDS * 4 + THREADS, failures.join("\n"));
}

/// A file this process has just written (through the same libnetcdf), opened by several threads
/// at once.
#[test]
fn a_file_just_written_here_loads_on_every_thread_at_once() {
    let dir = scratch("just_written");
    let copy = dir.join("written_here.nc");
    let path = ocean_data("WCOFS_subset.nc");
    let source = netcdf::open(&path).unwrap();
    {
        let mut out = netcdf::create(&copy).unwrap();
        for d in source.dimensions() {
            out.add_dimension(&d.name(), d.len()).unwrap();
        }
        for v in source.variables() {
            let dims: Vec<String> = v.dimensions().iter().map(|d| d.name()).collect();
            let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
            let values: Vec<f64> = v.get_values::<f64, _>(..).unwrap();
            let mut w = out.add_variable::<f64>(&v.name(), &dims).unwrap();
            for a in v.attributes() {
                if let Ok(value) = a.value() {
                    if a.name() != "_FillValue" {
                        w.put_attribute(&a.name(), value).unwrap();
                    }
                }
            }
            w.put_values(&values, ..).unwrap();
        }
    }
    drop(source);
    let start = Arc::new(Barrier::new(THREADS));
    let results: Vec<String> = (0..THREADS)
        .map(|_| {
            let (start, copy) = (start.clone(), copy.clone());
            std::thread::spawn(move || {
                start.wait();
                match load_netcdf(&copy, &options(0)) {
                    Ok(_) => String::new(),
                    Err(e) => e.to_string(),
                }
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|h| h.join().unwrap())
        .collect();
    let errors: Vec<&String> = results.iter().filter(|r| !r.is_empty()).collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(errors.is_empty(), "{errors:?}");
}
