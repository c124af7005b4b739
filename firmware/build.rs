//! Puts the board's memory map where cortex-m-rt's link.x looks for `memory.x` (the linker's
//! search path): memory-m4f.x (MPS2 AN386, Cortex-M4F), or memory-m7.x with the feature `m7`
//! (MPS2 AN500, Cortex-M7). No file in this folder may be named memory.x: the linker, run here,
//! would take it first.

use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let map: &[u8] = if std::env::var_os("CARGO_FEATURE_M7").is_some() {
        include_bytes!("memory-m7.x")
    } else {
        include_bytes!("memory-m4f.x")
    };
    std::fs::write(out.join("memory.x"), map).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory-m4f.x");
    println!("cargo:rerun-if-changed=memory-m7.x");
    println!("cargo:rerun-if-changed=build.rs");
}
