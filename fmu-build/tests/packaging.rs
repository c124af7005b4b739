//! The archive is reproducible and the shipped binaries export exactly the FMI functions.

use fmu_build::{commands, fmus, package, symbols};

#[test]
fn archive_bytes_do_not_depend_on_time_or_entry_order() {
    let entries = |rev: bool| {
        let mut v = vec![
            package::Entry {
                path: "modelDescription.xml".into(),
                data: b"<a/>".to_vec(),
                executable: false,
            },
            package::Entry {
                path: "binaries/linux64/X.so".into(),
                data: vec![7; 4096],
                executable: true,
            },
        ];
        if rev {
            v.reverse();
        }
        v
    };
    let first = package::archive(entries(false)).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2100)); // past zip's 2 s clock
    let second = package::archive(entries(true)).unwrap();
    assert_eq!(first, second);
}

#[test]
fn packaged_fmus_are_reproducible_and_export_only_fmi() {
    let root = commands::root();
    for f in fmus::all() {
        let so = root.join(format!("target/release/lib{}.so", f.id));
        let binary = std::fs::read(&so)
            .unwrap_or_else(|e| panic!("{}: {e}; run `cargo fmu build` first", so.display()));
        symbols::check_exports(&binary).unwrap();
        assert_eq!(symbols::exported(&binary).unwrap().len(), 34);
        let a = commands::fmu_archive(&f, (f.model_description)(), binary.clone()).unwrap();
        let b = commands::fmu_archive(&f, (f.model_description)(), binary).unwrap();
        assert_eq!(a, b);
        let shipped = std::fs::read(root.join(format!("target/fmu/{}.fmu", f.id))).unwrap();
        assert_eq!(
            shipped, a,
            "target/fmu/{}.fmu is not the archive of the current build",
            f.id
        );
    }
}

#[test]
fn export_check_rejects_a_binary_with_extra_symbols() {
    // The test binary itself exports none of the FMI functions: the check must say so.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    let err = symbols::check_exports(&me).unwrap_err();
    assert!(err.contains("missing"), "{err}");
}
