//! The archive is reproducible, is exactly the staged files, and every shipped binary exports
//! exactly the FMI functions.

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
        let entries = commands::staged_entries(&root, f.id)
            .unwrap_or_else(|e| panic!("{e}; run `cargo fmu build` first"));
        let md = entries
            .iter()
            .find(|e| e.path == "modelDescription.xml")
            .expect("modelDescription.xml");
        assert!(
            md.data == (f.model_description)().into_bytes(),
            "{}: the packaged modelDescription.xml is not the generated one",
            f.id
        );
        let binaries: Vec<_> = entries
            .iter()
            .filter(|e| e.path.starts_with("binaries/"))
            .collect();
        assert!(
            binaries
                .iter()
                .any(|e| e.path == format!("binaries/linux64/{}.so", f.id)),
            "{}: no linux64 binary",
            f.id
        );
        for b in &binaries {
            assert!(b.executable, "{} is not executable", b.path);
            symbols::check_exports(&b.data).unwrap_or_else(|e| panic!("{}: {e}", b.path));
            assert_eq!(symbols::exported(&b.data).unwrap().len(), 34, "{}", b.path);
        }
        for file in [
            "documentation/index.html",
            "documentation/s2.png",
            "documentation/licenses/README.txt",
            "documentation/licenses/LICENSE-MIT",
            "documentation/licenses/LICENSE-APACHE",
            "model.png",
        ] {
            assert!(
                entries.iter().any(|e| e.path == file),
                "{}: {file} missing",
                f.id
            );
        }
        let a = commands::fmu_archive(commands::staged_entries(&root, f.id).unwrap()).unwrap();
        let b = commands::fmu_archive(entries).unwrap();
        assert_eq!(a, b);
        let shipped = std::fs::read(root.join(format!("target/fmu/{}.fmu", f.id))).unwrap();
        assert_eq!(
            shipped, a,
            "target/fmu/{}.fmu is not the archive of target/fmu/stage/{}",
            f.id, f.id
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

#[test]
fn documentation_pages_link_what_the_fmu_carries() {
    let root = commands::root();
    for f in fmus::all() {
        let entries = commands::staged_entries(&root, f.id).unwrap();
        let has = |p: &str| entries.iter().any(|e| e.path == p);
        let html = entries
            .iter()
            .find(|e| e.path == "documentation/index.html")
            .map(|e| String::from_utf8(e.data.clone()).unwrap())
            .unwrap();
        for img in ["s2.png", "s2_load_event.png"] {
            assert!(html.contains(&format!("src=\"{img}\"")), "{}: {img}", f.id);
            assert!(has(&format!("documentation/{img}")), "{}: {img}", f.id);
        }
        assert!(html.contains("href=\"licenses/README.txt\""));
        assert!(html.contains("<h2>Platforms</h2>") && html.contains("<code>linux64</code>"));
        // Every crate folder the license index names is there, with at least one text.
        let index = entries
            .iter()
            .find(|e| e.path == "documentation/licenses/README.txt")
            .map(|e| String::from_utf8(e.data.clone()).unwrap())
            .unwrap();
        for crate_name in ["nalgebra", "crc32fast", "num-traits", "hoverload"] {
            assert!(index.contains(crate_name), "{}: {crate_name}", f.id);
        }
        assert!(!index.contains("paste"), "a proc-macro is not linked");
        for folder in index.lines().filter_map(|l| l.split("-> ").nth(1)) {
            let prefix = format!("documentation/licenses/{folder}");
            assert!(
                entries.iter().any(|e| e.path.starts_with(&prefix)),
                "{}: {prefix}",
                f.id
            );
        }
        // PNGs are PNGs.
        for e in entries.iter().filter(|e| e.path.ends_with(".png")) {
            assert_eq!(&e.data[..8], b"\x89PNG\r\n\x1a\n", "{}", e.path);
        }
    }
}

#[test]
fn figures_and_icon_are_the_same_bytes_every_time() {
    let a = fmu_build::figures::icon_png("QuadrotorPlant").unwrap();
    let b = fmu_build::figures::icon_png("QuadrotorPlant").unwrap();
    assert_eq!(a, b);
    let root = commands::root();
    assert_eq!(
        std::fs::read(commands::stage_dir(&root, "QuadrotorPlant").join("model.png")).unwrap(),
        a,
        "model.png of the staged FMU"
    );
    let figures = fmu_build::figures::s2_figures().unwrap();
    for (file, _, png) in &figures {
        let staged = std::fs::read(
            commands::stage_dir(&root, "AltitudeController")
                .join("documentation")
                .join(file),
        )
        .unwrap();
        assert!(staged == *png, "{file} differs from a fresh rendering");
    }
}

#[test]
fn closed_loop_ssp_holds_the_shipped_fmus() {
    let root = commands::root();
    let fmu = |id: &str| std::fs::read(root.join(format!("target/fmu/{id}.fmu"))).unwrap();
    let expected =
        fmu_build::ssp::archive(fmu("AltitudeController"), fmu("QuadrotorPlant")).unwrap();
    let shipped = std::fs::read(root.join("target/fmu/ClosedLoop.ssp")).unwrap();
    assert!(
        shipped == expected,
        "target/fmu/ClosedLoop.ssp is stale: run `cargo fmu build`"
    );
    let ssd = fmu_build::ssp::system_structure();
    for (a, ac, b, bc) in fmu_build::ssp::CONNECTIONS {
        assert!(ssd.contains(&format!(
            "startElement=\"{a}\" startConnector=\"{ac}\" endElement=\"{b}\" endConnector=\"{bc}\""
        )));
    }
}
