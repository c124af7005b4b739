//! The archive is reproducible, is exactly the staged files, and every shipped binary exports
//! exactly the FMI functions.

use fmu_build::fmus::Fmi;
use fmu_build::platforms::Platform;
use fmu_build::{assemble, commands, fmus, package, symbols};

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

fn shipped() -> Vec<fmus::FmuSpec> {
    fmus::shipped()
}

#[test]
fn packaged_fmus_are_reproducible_and_export_only_fmi() {
    let root = commands::root();
    for f in shipped() {
        let entries = assemble::staged_entries(&root, f.fmi, f.id)
            .unwrap_or_else(|e| panic!("{e}; run `cargo fmu build` first"));
        let md = entries
            .iter()
            .find(|e| e.path == "modelDescription.xml")
            .expect("modelDescription.xml");
        let linux64 = Platform::Linux64.archive_path(f.fmi, f.id);
        let so = entries
            .iter()
            .find(|e| e.path == linux64)
            .unwrap_or_else(|| panic!("{}: no {linux64}", f.id));
        assert!(
            md.data == assemble::packaged_description(&f, &so.data).into_bytes(),
            "{}: the packaged modelDescription.xml is not the generated one",
            f.id
        );
        let binaries: Vec<_> = entries
            .iter()
            .filter(|e| e.path.starts_with("binaries/"))
            .collect();
        for b in &binaries {
            assert!(b.executable, "{} is not executable", b.path);
            let platform = Platform::ALL
                .into_iter()
                .find(|p| p.archive_path(f.fmi, f.id) == b.path)
                .unwrap_or_else(|| panic!("{}: no platform of ours", b.path));
            if platform.is_darwin() {
                // zig's Mach-O linker leaves a few listed non-FMI symbols (symbols.rs).
                symbols::check_exports_besides(
                    &b.data,
                    f.fmi,
                    f.model_exchange,
                    symbols::is_darwin_extra_export,
                )
                .unwrap_or_else(|e| panic!("{}: {e}", b.path));
                continue;
            }
            symbols::check_exports(&b.data, f.fmi, f.model_exchange)
                .unwrap_or_else(|e| panic!("{}: {e}", b.path));
            assert_eq!(
                symbols::exported(&b.data).unwrap().len(),
                symbols::functions(f.fmi, f.model_exchange).len(),
                "{}",
                b.path
            );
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
        let a = package::archive(assemble::staged_entries(&root, f.fmi, f.id).unwrap()).unwrap();
        let b = package::archive(entries).unwrap();
        assert_eq!(a, b);
        let path = assemble::fmu_path(&root, f.fmi, f.id);
        let shipped = std::fs::read(&path).unwrap();
        assert_eq!(
            shipped,
            a,
            "{} is not the archive of {}",
            path.display(),
            assemble::stage_dir(&root, f.fmi, f.id).display()
        );
    }
}

#[test]
fn export_check_rejects_a_binary_with_extra_symbols() {
    // The test binary itself exports none of the FMI functions: the check must say so.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    for fmi in Fmi::ALL {
        let err = symbols::check_exports(&me, fmi, false).unwrap_err();
        assert!(err.contains("missing") && err.contains(fmi.name()), "{err}");
    }
}

#[test]
fn documentation_pages_link_what_the_fmu_carries() {
    let root = commands::root();
    for f in shipped() {
        let entries = assemble::staged_entries(&root, f.fmi, f.id).unwrap();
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
        let linux = Platform::Linux64.folder(f.fmi);
        assert!(
            html.contains("<h2>Platforms</h2>") && html.contains(&format!("<code>{linux}</code>")),
            "{} {}",
            f.fmi.name(),
            f.id
        );
        assert!(html.contains(&format!(
            "<title>{} — {} Co-Simulation FMU",
            f.id,
            f.fmi.name()
        )));
        // The FMI 3.0 page says what the FMU does not offer, and why.
        let scope = html.contains("FMI 3.0: what this FMU offers and what not");
        assert_eq!(scope, f.fmi == Fmi::V3, "{} {}", f.fmi.name(), f.id);
        if scope {
            for refused in [
                "Model Exchange",
                "Scheduled Execution",
                "Event Mode",
                "Configuration Mode",
                "fmi3Error",
                "earlyReturn",
            ] {
                assert!(html.contains(refused), "{}: {refused}", f.id);
            }
            assert!(
                !html.contains("fmi2"),
                "{}: FMI 2.0 names on the FMI 3.0 page",
                f.id
            );
        }
        // Every crate folder the license index names is there, with at least one text.
        let index = entries
            .iter()
            .find(|e| e.path == "documentation/licenses/README.txt")
            .map(|e| String::from_utf8(e.data.clone()).unwrap())
            .unwrap();
        for crate_name in ["crc32fast", "cfg-if", "hoverload"] {
            assert!(index.contains(crate_name), "{}: {crate_name}", f.id);
        }
        for dev_only in ["proptest", "criterion", "libloading"] {
            assert!(
                !index.contains(dev_only),
                "{}: a dev-dependency is not linked: {dev_only}",
                f.id
            );
        }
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
        std::fs::read(assemble::stage_dir(&root, Fmi::V2, "QuadrotorPlant").join("model.png"))
            .unwrap(),
        a,
        "model.png of the staged FMU"
    );
    let figures = fmu_build::figures::s2_figures().unwrap();
    for (file, _, png) in &figures {
        let staged = std::fs::read(
            assemble::stage_dir(&root, Fmi::V2, "AltitudeController")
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
    let fmu = |id: &str| std::fs::read(assemble::fmu_path(&root, Fmi::V2, id)).unwrap();
    for which in fmu_build::ssp::Loop::ALL {
        let expected =
            fmu_build::ssp::archive_of(which, fmu("AltitudeController"), fmu("QuadrotorPlant"))
                .unwrap();
        let name = which.file_name();
        let shipped = std::fs::read(assemble::out_dir(&root, Fmi::V2).join(&name)).unwrap();
        assert!(
            shipped == expected,
            "target/fmu/{name} is stale: run `cargo fmu build`"
        );
    }
    let ssd = fmu_build::ssp::system_structure();
    for (a, ac, b, bc) in fmu_build::ssp::CONNECTIONS {
        assert!(ssd.contains(&format!(
            "startElement=\"{a}\" startConnector=\"{ac}\" endElement=\"{b}\" endConnector=\"{bc}\""
        )));
    }
}
