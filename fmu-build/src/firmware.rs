//! `cargo fmu firmware` (issue 17 point 4): the bare-metal L14 example in `firmware/` built for
//! the Cortex-M4F (`thumbv7em-none-eabihf`), booted on qemu-system-arm's ARM MPS2 AN386 board
//! with semihosting, its output passed through (the last line: L14's hash as its first word);
//! and the image's footprint read from its ELF sections and symbols.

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
/// qemu's machine: ARM MPS2 with the AN386 FPGA image, a Cortex-M4 with FPU (firmware/memory.x).
pub const MACHINE: &str = "mps2-an386";
/// The emulator (Debian: qemu-system-arm).
pub const QEMU: &str = "qemu-system-arm";
/// Longer than any healthy run (about a second); a hung image is killed and reported.
const QEMU_TIMEOUT: Duration = Duration::from_secs(120);

/// The firmware crate (its own workspace).
pub fn crate_dir(root: &Path) -> PathBuf {
    root.join("firmware")
}

/// Where `cargo build --release` in `firmware/` puts the image (firmware/.cargo/config.toml).
pub fn elf_path(root: &Path) -> PathBuf {
    root.join("target/firmware")
        .join(TRIPLE)
        .join("release/hoverload-firmware")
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

/// `cargo build --release --locked` of `firmware/`; the image's path.
pub fn build(root: &Path) -> Result<PathBuf, String> {
    run(
        cargo()
            .current_dir(crate_dir(root))
            .args(["build", "--release", "--locked", "--quiet"]),
        "cargo build (firmware/, thumbv7em-none-eabihf)",
    )?;
    Ok(elf_path(root))
}

/// The firmware's lints: rustfmt and clippy with warnings as errors, for its own target.
pub fn lints(root: &Path) -> Result<(), String> {
    run(
        cargo()
            .current_dir(crate_dir(root))
            .args(["fmt", "--check"]),
        "cargo fmt --check (firmware/)",
    )?;
    run(
        cargo().current_dir(crate_dir(root)).args([
            "clippy",
            "--release",
            "--locked",
            "--quiet",
            "--",
            "-D",
            "warnings",
        ]),
        "cargo clippy (firmware/)",
    )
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

/// The qemu command that boots `elf` with semihosting on the host's stdout.
pub fn qemu_command(elf: &Path) -> Command {
    let mut cmd = Command::new(QEMU);
    cmd.args([
        "-machine",
        MACHINE,
        "-nographic",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
    ])
    .arg(elf);
    cmd
}

/// Boot `elf` on the board; the run, if qemu exited with status 0 (the firmware's
/// `debug::exit(EXIT_SUCCESS)`) and the last line is `<16 hex digits> L14`.
pub fn run_qemu(elf: &Path) -> Result<QemuRun, String> {
    let mut cmd = qemu_command(elf);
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

/// `cargo fmu firmware`: build, print the footprint, boot under qemu and pass its output
/// through, so the last line is the firmware's: L14's hash, then " L14".
pub fn command(root: &Path) -> Result<(), String> {
    let missing = missing_tools();
    if !missing.is_empty() {
        return Err(format!(
            "cargo fmu firmware needs {}",
            missing.join(" and ")
        ));
    }
    let elf = build(root)?;
    let bytes = std::fs::read(&elf).map_err(|e| format!("{}: {e}", elf.display()))?;
    print!("{}", footprint_table(&footprint(&bytes)?));
    let qemu = run_qemu(&elf)?;
    println!(
        "fmu-build: {QEMU} -machine {MACHINE}: exited 0 in {:.2} s",
        qemu.elapsed.as_secs_f64()
    );
    print!("{}", qemu.output);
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
