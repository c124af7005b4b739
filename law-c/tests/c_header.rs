//! `include/hoverload_law.h` is what cbindgen generates from `src/lib.rs` with `cbindgen.toml`:
//! the header is committed (a flight stack's build needs no Rust tool to read it) and this test
//! fails when it drifts, as fmu-build's model_description test does for the model descriptions.
//! `HOVERLOAD_WRITE_HEADER=1` (what `cargo fmu describe` sets) writes it instead.
use std::path::Path;

#[test]
fn committed_header_is_the_generated_one() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    let path = dir.join("include/hoverload_law.h");
    if std::env::var("HOVERLOAD_WRITE_HEADER").as_deref() == Ok("1") {
        std::fs::write(&path, &generated).expect("write the header");
        eprintln!("wrote {}", path.display());
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is not what cbindgen generates from src/lib.rs: run `cargo fmu describe` \
         (or HOVERLOAD_WRITE_HEADER=1 cargo test -p hoverload-law-c --test c_header)",
        path.display()
    );
    // The functions and the storage size of the README's example are there.
    for f in [
        "hoverload_law_default_params",
        "hoverload_law_init",
        "hoverload_law_new",
        "hoverload_law_step",
        "hoverload_law_outputs",
        "hoverload_law_free",
        "HOVERLOAD_LAW_STORAGE_WORDS",
    ] {
        assert!(generated.contains(f), "{f}");
    }
}
