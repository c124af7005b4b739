//! `cargo fmu firmware` (issue 17 point 4): the bare-metal L14 example in `firmware/` built for
//! two boards qemu-system-arm emulates, the ARM MPS2 with the AN386 image (Cortex-M4F: its FPU is
//! single precision, so the law's f64 runs in soft-float) and with the AN500 image (Cortex-M7,
//! built with `target-cpu=cortex-m7`: the law's f64 on its double-precision FPU), each booted with
//! semihosting and its output passed through (the last line: the M4F's L14 hash as its first
//! word); and the images' footprint read from their ELF sections and symbols.

use crate::platforms;
use crate::process::{cargo, run};
use object::{Object, ObjectSection, ObjectSymbol, SectionFlags, SymbolKind};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The Rust target of the Cortex-M4F and M7 with their FPU (hard-float ABI), the law's no_std
/// target.
pub const TRIPLE: &str = crate::commands::LAW_NO_STD_TRIPLE;
/// The emulator (Debian: qemu-system-arm).
pub const QEMU: &str = "qemu-system-arm";
/// Longer than any healthy run (about a second); a hung image is killed and reported.
const QEMU_TIMEOUT: Duration = Duration::from_secs(120);

/// A board the firmware is built for and booted on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Board {
    /// MPS2 AN386: Cortex-M4 with FPv4-SP (firmware/memory-m4f.x); the default build.
    M4f,
    /// MPS2 AN500: Cortex-M7 with FPv5-D16 (feature `m7`, firmware/memory-m7.x).
    M7,
}

impl Board {
    /// Both, in the order `cargo fmu firmware` runs them (the M4F, the reference board, last).
    pub const ALL: [Board; 2] = [Board::M7, Board::M4f];

    /// What the board is, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Board::M4f => "Cortex-M4F (MPS2 AN386)",
            Board::M7 => "Cortex-M7 (MPS2 AN500)",
        }
    }

    /// qemu's `-machine`.
    pub fn machine(self) -> &'static str {
        match self {
            Board::M4f => "mps2-an386",
            Board::M7 => "mps2-an500",
        }
    }

    /// The rustc flags of its build: the link script (as firmware/.cargo/config.toml gives it to a
    /// plain `cargo build`), and for the M7 its CPU, which brings its double-precision FPU.
    fn rustflags(self) -> &'static str {
        match self {
            Board::M4f => "-C link-arg=-Tlink.x",
            Board::M7 => "-C link-arg=-Tlink.x -C target-cpu=cortex-m7",
        }
    }

    /// Its cargo target directory (the two builds differ in flags and features).
    fn target_dir(self, root: &Path) -> PathBuf {
        root.join(match self {
            Board::M4f => "target/firmware",
            Board::M7 => "target/firmware-m7",
        })
    }

    /// Where its release build puts the image.
    pub fn elf_path(self, root: &Path) -> PathBuf {
        self.target_dir(root)
            .join(TRIPLE)
            .join("release/hoverload-firmware")
    }
}

/// The firmware crate (its own workspace).
pub fn crate_dir(root: &Path) -> PathBuf {
    root.join("firmware")
}

/// What is missing to build and run the firmware: one message per piece.
pub fn missing_tools() -> Vec<String> {
    let mut missing = Vec::new();
    if !platforms::has_rust_target(platforms::rust_sysroot().as_deref(), TRIPLE) {
        missing.push(format!("the Rust target (rustup target add {TRIPLE})"));
    }
    if platforms::which(QEMU).is_none() {
        missing.push(format!("{QEMU} (apt-get install qemu-system-arm)"));
    }
    missing
}

/// `cargo build --release --locked` of `firmware/` for `board`; the image's path. The flags are
/// set here whatever the caller's environment holds.
pub fn build(root: &Path, board: Board) -> Result<PathBuf, String> {
    let mut cmd = cargo();
    cmd.current_dir(crate_dir(root))
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env("RUSTFLAGS", board.rustflags())
        .args(["build", "--release", "--locked", "--quiet", "--target-dir"])
        .arg(board.target_dir(root));
    if board == Board::M7 {
        cmd.args(["--features", "m7"]);
    }
    run(
        &mut cmd,
        &format!("cargo build (firmware/, {TRIPLE}, {})", board.name()),
    )?;
    Ok(board.elf_path(root))
}

/// The firmware's lints: rustfmt and clippy with warnings as errors, for its own target.
pub fn lints(root: &Path) -> Result<(), String> {
    run(
        cargo()
            .current_dir(crate_dir(root))
            .args(["fmt", "--check"]),
        "cargo fmt --check (firmware/)",
    )?;
    for features in [&[][..], &["--features", "m7"][..]] {
        run(
            cargo()
                .current_dir(crate_dir(root))
                .args(["clippy", "--release", "--locked", "--quiet"])
                .args(features)
                .args(["--", "-D", "warnings"]),
            &format!("cargo clippy (firmware/ {})", features.join(" ")),
        )?;
    }
    Ok(())
}

/// One boot of the image under qemu.
#[derive(Debug)]
pub struct QemuRun {
    /// Everything the firmware printed over semihosting.
    pub output: String,
    /// The first word of the last line: L14's hash.
    pub hash: String,
    /// Wall-clock time from starting qemu to its exit.
    pub elapsed: Duration,
}

/// The qemu command that boots `elf` on `board` with semihosting on the host's stdout.
pub fn qemu_command(elf: &Path, board: Board) -> Command {
    let mut cmd = Command::new(QEMU);
    cmd.args([
        "-machine",
        board.machine(),
        "-nographic",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
    ])
    .arg(elf);
    cmd
}

/// Boot `elf` on `board`; the run, if qemu exited with status 0 (the firmware's
/// `debug::exit(EXIT_SUCCESS)`) and the last line is `<16 hex digits> L14`.
pub fn run_qemu(elf: &Path, board: Board) -> Result<QemuRun, String> {
    let mut cmd = qemu_command(elf, board);
    let start = Instant::now();
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {QEMU}: {e}"))?;
    let mut stdout = child.stdout.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| format!("{QEMU}: {e}"))? {
            break status;
        }
        if start.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "{cmd:?}: no exit after {} s (killed)",
                QEMU_TIMEOUT.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let elapsed = start.elapsed();
    let output = reader.join().unwrap_or_default();
    if !status.success() {
        return Err(format!("{cmd:?} failed ({status}):\n{output}"));
    }
    let last = output.lines().last().unwrap_or_default();
    let hash = last.split_whitespace().next().unwrap_or_default();
    if !(hash.len() == 16 && hash.bytes().all(|b| b.is_ascii_hexdigit()) && last.ends_with(" L14"))
    {
        return Err(format!("{cmd:?}: last line {last:?}, not '<hash> L14'"));
    }
    Ok(QemuRun {
        hash: hash.to_owned(),
        output,
        elapsed,
    })
}

/// Where the bytes of the image go, from its sections: flash holds what is loaded (code,
/// read-only data, the initial values of .data), RAM what is written (.data, .bss, .uninit) and
/// the stack below it.
#[derive(Debug, Default, PartialEq)]
pub struct Footprint {
    /// .vector_table + .text + .rodata + .data (its load image), bytes.
    pub flash: u64,
    /// .data + .bss + .uninit, bytes (the stack comes on top: measured at run time).
    pub static_ram: u64,
    /// The sized symbols by who they belong to: (part, flash bytes, static RAM bytes).
    pub parts: Vec<(Part, u64, u64)>,
}

/// Who a symbol of the image belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Part {
    /// hoverload-law, the firmware's calls into it (module `law_calls`, where its inlined code
    /// lands) and the `libm` crate it evaluates its elementary functions with.
    Law,
    /// The soft-float f64 routines of compiler-builtins (`__aeabi_d*`, ...): the Cortex-M4F's
    /// FPU is single precision, so the law's f64 arithmetic runs in these (the harness's too).
    SoftFloat,
    /// Everything else: vector table, cortex-m-rt, semihosting, core::fmt, the L14 harness.
    Board,
}

impl Part {
    /// Every part, in the table's order.
    pub const ALL: [Part; 3] = [Part::Law, Part::SoftFloat, Part::Board];

    /// The row label of the footprint table.
    pub fn label(self) -> &'static str {
        match self {
            Part::Law => "the law (hoverload-law, libm)",
            Part::SoftFloat => "f64 soft-float (compiler-builtins)",
            Part::Board => "runtime, semihosting, fmt, L14 harness",
        }
    }

    /// The part a (mangled or plain) symbol name belongs to.
    pub fn of(name: &str) -> Part {
        if name.contains("hoverload_law") || name.contains("law_calls") || name.contains("4libm") {
            Part::Law
        } else if is_soft_float_routine(name) {
            Part::SoftFloat
        } else {
            Part::Board
        }
    }
}

/// One of compiler-builtins' floating-point routines: its `float` module, the ARM EABI names
/// of the f64 operations and conversions (`__aeabi_dadd`, `__aeabi_dcmplt`, `__aeabi_d2f`,
/// `__aeabi_ul2d`, ...; not its memory and integer-division helpers) and the plain names they
/// alias.
fn is_soft_float_routine(name: &str) -> bool {
    if let Some(rest) = name.strip_prefix("__aeabi_") {
        return rest.starts_with('d') || rest.ends_with("2d");
    }
    if name.contains("compiler_builtins") {
        return name.contains("5float");
    }
    const F64: [&str; 16] = [
        "__adddf3",
        "__subdf3",
        "__muldf3",
        "__divdf3",
        "__eqdf2",
        "__nedf2",
        "__ltdf2",
        "__ledf2",
        "__gtdf2",
        "__gedf2",
        "__unorddf2",
        "__floatundidf",
        "__floatsidf",
        "__fixdfsi",
        "__extendsfdf2",
        "__truncdfsf2",
    ];
    F64.contains(&name)
}

/// Whether a section's bytes go to flash and to RAM.
fn placement(name: &str) -> (bool, bool) {
    match name {
        ".vector_table" | ".text" | ".rodata" => (true, false),
        ".data" => (true, true),
        ".bss" | ".uninit" => (false, true),
        _ => (false, false),
    }
}

/// The footprint of the ELF image `bytes`.
pub fn footprint(bytes: &[u8]) -> Result<Footprint, String> {
    let file = object::File::parse(bytes).map_err(|e| format!("not an ELF image: {e}"))?;
    let mut f = Footprint::default();
    let mut placed = std::collections::BTreeMap::new();
    for section in file.sections() {
        let SectionFlags::Elf { sh_flags } = section.flags() else {
            continue;
        };
        if sh_flags & u64::from(object::elf::SHF_ALLOC) == 0 {
            continue;
        }
        let (flash, ram) = placement(section.name().unwrap_or_default());
        f.flash += if flash { section.size() } else { 0 };
        f.static_ram += if ram { section.size() } else { 0 };
        placed.insert(section.index().0, (flash, ram));
    }
    let mut parts: Vec<(Part, u64, u64)> = Part::ALL.iter().map(|&p| (p, 0, 0)).collect();
    // One symbol per address (an alias such as __aeabi_dadd = __adddf3 counts once); Thumb code
    // symbols have bit 0 set.
    let mut seen = std::collections::BTreeSet::new();
    for sym in file.symbols() {
        if !matches!(sym.kind(), SymbolKind::Text | SymbolKind::Data) || sym.size() == 0 {
            continue;
        }
        let Some(&(flash, ram)) = sym.section_index().and_then(|i| placed.get(&i.0)) else {
            continue;
        };
        if !seen.insert(sym.address() & !1) {
            continue;
        }
        let part = Part::of(sym.name().unwrap_or_default());
        let row = parts.iter_mut().find(|r| r.0 == part).expect("every part");
        row.1 += if flash { sym.size() } else { 0 };
        row.2 += if ram { sym.size() } else { 0 };
    }
    f.parts = parts;
    Ok(f)
}

/// The footprint as a Markdown table (README "Firmware" has the figures of the last run).
pub fn footprint_table(f: &Footprint) -> String {
    let mut s =
        String::from("| what | flash, bytes | static RAM, bytes |\n| --- | ---: | ---: |\n");
    for (part, flash, ram) in &f.parts {
        s += &format!("| {} | {flash} | {ram} |\n", part.label());
    }
    s += &format!(
        "| whole image (its sections) | {} | {} |\n",
        f.flash, f.static_ram
    );
    s
}

/// `cargo fmu firmware`: for each board build, print the footprint, boot under qemu and pass its
/// output through; the M4F last, so the last line is its: L14's hash, then " L14". Fails when
/// the boards' hashes differ.
pub fn command(root: &Path) -> Result<(), String> {
    let missing = missing_tools();
    if !missing.is_empty() {
        return Err(format!(
            "cargo fmu firmware needs {}",
            missing.join(" and ")
        ));
    }
    let mut hashes = Vec::new();
    for board in Board::ALL {
        let elf = build(root, board)?;
        let bytes = std::fs::read(&elf).map_err(|e| format!("{}: {e}", elf.display()))?;
        println!("{}: {}", board.name(), elf.display());
        print!("{}", footprint_table(&footprint(&bytes)?));
        let qemu = run_qemu(&elf, board)?;
        println!(
            "fmu-build: {QEMU} -machine {}: exited 0 in {:.2} s",
            board.machine(),
            qemu.elapsed.as_secs_f64()
        );
        print!("{}", qemu.output);
        hashes.push((board, qemu.hash));
    }
    if hashes.iter().any(|(_, h)| *h != hashes[0].1) {
        return Err(format!("the boards' L14 hashes differ: {hashes:?}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_are_attributed_by_crate() {
        assert_eq!(
            Part::of("_ZN13hoverload_law10controller4step17h0123456789abcdefE"),
            Part::Law
        );
        assert_eq!(
            Part::of("_ZN18hoverload_firmware9law_calls4step17h0123456789abcdefE"),
            Part::Law
        );
        assert_eq!(Part::of("_ZN4libm4math3cos3cos17h0123E"), Part::Law);
        assert_eq!(Part::of("__aeabi_dmul"), Part::SoftFloat);
        assert_eq!(Part::of("__adddf3"), Part::SoftFloat);
        assert_eq!(Part::of("__aeabi_ul2d"), Part::SoftFloat);
        assert_eq!(Part::of("__aeabi_d2f"), Part::SoftFloat);
        assert_eq!(Part::of("__aeabi_uldivmod"), Part::Board);
        assert_eq!(Part::of("__aeabi_memcpy4"), Part::Board);
        assert_eq!(
            Part::of("_ZN17compiler_builtins3mem6memcpy17h01E"),
            Part::Board
        );
        assert_eq!(
            Part::of("_ZN17compiler_builtins5float3add7__adddf317h01E"),
            Part::SoftFloat
        );
        assert_eq!(Part::of("Reset"), Part::Board);
        assert_eq!(Part::of("_ZN4core3fmt9Formatter3pad17h0123E"), Part::Board);
    }
}
