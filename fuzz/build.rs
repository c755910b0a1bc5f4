//! Without the feature `static-netcdf`, links libnetcdf and HDF5 from the static libraries in
//! `NETCDF_DIR`/lib and `HDF5_DIR`/lib (run.sh points them at copies of the project's own release
//! build of the two): netcdf-sys and hdf5-sys ask only for `-lnetcdf -lhdf5 -lhdf5_hl`, in an
//! order static archives do not resolve, so the archives are given once more at the end of the
//! link, in a group, with the system libraries they use.
fn main() {
    println!("cargo::rerun-if-env-changed=NETCDF_DIR");
    println!("cargo::rerun-if-env-changed=HDF5_DIR");
    if std::env::var_os("CARGO_FEATURE_STATIC_NETCDF").is_some() {
        return;
    }
    let (Some(netcdf), Some(hdf5)) = (std::env::var_os("NETCDF_DIR"), std::env::var_os("HDF5_DIR")) else { return };
    let (netcdf, hdf5) = (std::path::PathBuf::from(netcdf), std::path::PathBuf::from(hdf5));
    println!("cargo::rustc-link-arg=-Wl,--start-group");
    for archive in [netcdf.join("lib/libnetcdf.a"), hdf5.join("lib/libhdf5_hl.a"), hdf5.join("lib/libhdf5.a")] {
        assert!(archive.is_file(), "{} is missing", archive.display());
        println!("cargo::rerun-if-changed={}", archive.display());
        println!("cargo::rustc-link-arg={}", archive.display());
    }
    println!("cargo::rustc-link-arg=-Wl,--end-group");
    for lib in ["-lz", "-lm", "-ldl", "-lpthread"] {
        println!("cargo::rustc-link-arg={lib}");
    }
}
