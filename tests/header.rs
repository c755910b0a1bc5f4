//! The committed header must be exactly what the pinned cbindgen generates from `src/ffi/`.
//! Set `OCEAN_NAV_BLESS=1` to rewrite it.

use std::path::Path;

#[test]
fn header_matches_cbindgen_output() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let mut generated = Vec::new();
    cbindgen::Builder::new().with_crate(root).with_config(config).generate().expect("cbindgen generates the header").write(&mut generated);
    let generated = String::from_utf8(generated).expect("header is UTF-8");
    let path = root.join("include/ocean_nav.h");
    if std::env::var_os("OCEAN_NAV_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/ocean_nav.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/ocean_nav.h differs from cbindgen's output; run `OCEAN_NAV_BLESS=1 cargo test --test header` and commit it"
    );
}
