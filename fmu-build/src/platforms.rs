//! The platforms the FMU binaries are built for, the tools each needs, and the checks every
//! built binary must pass before it is packaged.
//!
//! * `linux64`: `x86_64-unknown-linux-gnu`. Shipped from `cargo-zigbuild` (zig as the linker,
//!   against glibc 2.17 stubs; both from the pinned `.venv`), so the `.so` loads on any
//!   glibc >= 2.17; a build that cannot reach that floor fails, unless `--native` asks for
//!   plain cargo, whose binary needs the build machine's glibc (and the FMU says so).
//!   `cargo fmu test` also makes the plain cargo build: the workspace's C-ABI tests load it
//!   (`target/release/lib<id>.so`, FMI 3.0: `lib<id>_fmi3.so`).
//! * `win64`: `x86_64-pc-windows-gnu`, cross-linked with Debian's MinGW-w64
//!   (`x86_64-w64-mingw32-gcc`, set as the linker in `.cargo/config.toml`). Built by
//!   `cargo fmu build` whenever the Rust target and the linker are installed; asked for with
//!   `--platforms linux64,win64` it is an error when one is missing.
//! * `aarch64-linux`: `aarch64-unknown-linux-gnu`, cross-linked by cargo-zigbuild against glibc
//!   2.17 stubs like linux64 (2.17 is also the first glibc with an aarch64 port). Run in the
//!   tests under qemu-user (Debian `qemu-user`, the driver cross-compiled with
//!   `gcc-aarch64-linux-gnu` against `libc6-dev-arm64-cross`).
//! * `darwin64` (FMI 3.0 `x86_64-darwin`) and `aarch64-darwin`: `x86_64-apple-darwin`,
//!   `aarch64-apple-darwin`, cross-linked by cargo-zigbuild (zig brings the macOS libSystem
//!   stubs). Built and checked (exports, loaded libraries, no C math), not run: there is no
//!   macOS here.
//!
//! The three zig-linked ones need only their Rust target (`rustup target add`); `cargo fmu
//! build` builds each one whose target is installed, and `--platforms` asks for them by name.

use crate::fmus::Fmi;
use object::read::elf::{ElfFile64, Sym};
use object::{Endianness, Object, SymbolIndex, elf};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const LINUX64_TRIPLE: &str = "x86_64-unknown-linux-gnu";
pub const WIN64_TRIPLE: &str = "x86_64-pc-windows-gnu";
/// The cross linker for win64 and the Debian package that has it.
pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
pub const MINGW_DEBIAN_PACKAGE: &str = "gcc-mingw-w64-x86-64";
/// The oldest glibc the shipped linux64 binaries load on.
pub const GLIBC_FLOOR: (u32, u32) = (2, 17);

/// DLLs a win64 binary may import: they ship with every Windows 10 and later (the oldest
/// Windows Rust's x86_64-pc-windows-gnu standard library supports), so the DLL needs nothing
/// installed beside it. Compared case-insensitively; `api-ms-win-core-*` are API sets that
/// Windows resolves to its own system DLLs.
/// * `KERNEL32.dll`: the Win32 base API (heap, files, TLS, critical sections, unwinding:
///   RtlCaptureContext / RtlVirtualUnwind / RaiseException for Rust panics caught at the ABI);
/// * `msvcrt.dll`: the C runtime MinGW-w64 links against (memcpy, calloc, sin, ...);
/// * `ntdll.dll`: NtWriteFile, RtlNtStatusToDosError (Rust's stderr writer);
/// * `api-ms-win-core-synch-l1-2-0.dll`: WaitOnAddress / WakeByAddress* (Rust's Mutex, Once);
/// * `bcryptprimitives.dll` (ProcessPrng), `bcrypt.dll`, `advapi32.dll`, `userenv.dll`,
///   `ws2_32.dll`: other system DLLs Rust's std imports for features the models do not use
///   today (random hash seeds, the environment, sockets): allowed, so that a std upgrade that
///   pulls one in does not break the build, but the test lists exactly what is imported now.
///
/// Anything else — `libgcc_s_seh-1.dll`, `libwinpthread-1.dll`, `libstdc++-6.dll`, any
/// MinGW runtime DLL — fails the build: it would have to be shipped beside the FMU.
pub const WIN64_ALLOWED_IMPORTS: &[&str] = &[
    "kernel32.dll",
    "msvcrt.dll",
    "ntdll.dll",
    "bcryptprimitives.dll",
    "bcrypt.dll",
    "advapi32.dll",
    "userenv.dll",
    "ws2_32.dll",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    /// aarch64 Linux (companion computers, HIL rigs), glibc 2.17 floor like linux64.
    Aarch64Linux,
    /// x86_64 macOS.
    Darwin64,
    /// aarch64 macOS (Apple silicon).
    Aarch64Darwin,
}

/// The Rust target triples of the platforms cross-linked by cargo-zigbuild (besides linux64).
pub const AARCH64_LINUX_TRIPLE: &str = "aarch64-unknown-linux-gnu";
pub const DARWIN64_TRIPLE: &str = "x86_64-apple-darwin";
pub const AARCH64_DARWIN_TRIPLE: &str = "aarch64-apple-darwin";

impl Platform {
    pub const ALL: [Platform; 5] = [
        Platform::Linux64,
        Platform::Win64,
        Platform::Aarch64Linux,
        Platform::Darwin64,
        Platform::Aarch64Darwin,
    ];

    /// The platforms cargo-zigbuild cross-links (zig as the linker; nothing else to install but
    /// the Rust target): built by default whenever their Rust target is installed.
    pub const ZIG_CROSS: [Platform; 3] = [
        Platform::Aarch64Linux,
        Platform::Darwin64,
        Platform::Aarch64Darwin,
    ];

    /// The FMI 2.0 platform folder name under `binaries/` (also the name `--platforms` takes).
    /// FMI 2.0 names only win/linux/darwin 32/64; for aarch64 the folder is the FMI 3.0 tuple,
    /// as FMPy and the FMI 2.0 tools that load aarch64 binaries look for it.
    pub fn name(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Aarch64Linux => "aarch64-linux",
            Platform::Darwin64 => "darwin64",
            Platform::Aarch64Darwin => "aarch64-darwin",
        }
    }

    /// The platform folder under `binaries/` in an FMU of version `fmi`: FMI 2.0's names, or
    /// FMI 3.0's platform tuples (`<arch>-<os>`, FMI 3.0.2 section 2.5.1.4).
    pub fn folder(self, fmi: Fmi) -> &'static str {
        match (fmi, self) {
            (Fmi::V2, p) => p.name(),
            (Fmi::V3, Platform::Linux64) => "x86_64-linux",
            (Fmi::V3, Platform::Win64) => "x86_64-windows",
            (Fmi::V3, Platform::Aarch64Linux) => "aarch64-linux",
            (Fmi::V3, Platform::Darwin64) => "x86_64-darwin",
            (Fmi::V3, Platform::Aarch64Darwin) => "aarch64-darwin",
        }
    }

    /// The Rust target triple.
    pub fn triple(self) -> &'static str {
        match self {
            Platform::Linux64 => LINUX64_TRIPLE,
            Platform::Win64 => WIN64_TRIPLE,
            Platform::Aarch64Linux => AARCH64_LINUX_TRIPLE,
            Platform::Darwin64 => DARWIN64_TRIPLE,
            Platform::Aarch64Darwin => AARCH64_DARWIN_TRIPLE,
        }
    }

    /// What cargo-zigbuild is given as `--target` for a zig-linked platform: the Linux ones
    /// with the glibc floor to link against.
    pub fn zig_target(self) -> String {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => {
                format!("{}.{}.{}", self.triple(), GLIBC_FLOOR.0, GLIBC_FLOOR.1)
            }
            _ => self.triple().to_owned(),
        }
    }

    pub fn is_linux(self) -> bool {
        matches!(self, Platform::Linux64 | Platform::Aarch64Linux)
    }

    pub fn is_darwin(self) -> bool {
        matches!(self, Platform::Darwin64 | Platform::Aarch64Darwin)
    }

    pub fn parse(name: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The binary's file name for model identifier `id`.
    pub fn file_name(self, id: &str) -> String {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => format!("{id}.so"),
            Platform::Win64 => format!("{id}.dll"),
            Platform::Darwin64 | Platform::Aarch64Darwin => format!("{id}.dylib"),
        }
    }

    /// The binary's path inside an FMU of version `fmi`.
    pub fn archive_path(self, fmi: Fmi, id: &str) -> String {
        format!("binaries/{}/{}", self.folder(fmi), self.file_name(id))
    }
}

/// cargo's target directory: `$CARGO_TARGET_DIR` (relative to the workspace root when
/// relative), else `<root>/target`. Everything fmu-build writes goes below it.
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => root.join(dir),
        _ => root.join("target"),
    }
}

/// The first `name` on `PATH` that is a file.
pub fn which(name: &str) -> Option<PathBuf> {
    which_in(&std::env::var_os("PATH")?, name)
}

/// The first `name` in the folders of `path` (a `PATH`-style list) that is a file.
pub fn which_in(path: &std::ffi::OsStr, name: &str) -> Option<PathBuf> {
    std::env::split_paths(path)
        .map(|dir| dir.join(name))
        .find(|candidate| candidate.is_file())
}

/// The Rust sysroot of the toolchain cargo uses.
pub fn rust_sysroot() -> Option<PathBuf> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let out = Command::new(rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

/// Whether the Rust standard library of `triple` is installed in `sysroot`.
pub fn has_rust_target(sysroot: Option<&Path>, triple: &str) -> bool {
    sysroot
        .map(|s| s.join("lib/rustlib").join(triple).join("lib").is_dir())
        .unwrap_or(false)
}

/// `Ok` when the zig-linked platform `p` (one of [`Platform::ZIG_CROSS`]) can be built here
/// (its Rust target is installed; cargo-zigbuild and zig come with `.venv`), else what is
/// missing and how to install it.
pub fn zig_cross_toolchain(p: Platform, sysroot: Option<&Path>) -> Result<(), String> {
    if has_rust_target(sysroot, p.triple()) {
        Ok(())
    } else {
        Err(format!(
            "{} cannot be built: the Rust target {t} is not installed (rustup target add {t})",
            p.name(),
            t = p.triple()
        ))
    }
}

/// What win64 lacks, given the Rust sysroot and a `PATH`: one message per missing piece,
/// naming how to install it.
pub fn win64_missing(sysroot: Option<&Path>, path: &std::ffi::OsStr) -> Vec<String> {
    let mut missing = Vec::new();
    if !has_rust_target(sysroot, WIN64_TRIPLE) {
        missing.push(format!(
            "the Rust target {WIN64_TRIPLE} is not installed (rustup target add {WIN64_TRIPLE})"
        ));
    }
    if which_in(path, MINGW_GCC).is_none() {
        missing.push(format!(
            "the linker {MINGW_GCC} is not on PATH (Debian package {MINGW_DEBIAN_PACKAGE}: apt-get install {MINGW_DEBIAN_PACKAGE})"
        ));
    }
    missing
}

/// `Ok` when win64 can be built here, else what is missing and how to install it.
pub fn win64_toolchain() -> Result<(), String> {
    let missing = win64_missing(
        rust_sysroot().as_deref(),
        &std::env::var_os("PATH").unwrap_or_default(),
    );
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!("win64 cannot be built: {}", missing.join("; ")))
    }
}

/// A usable cargo-zigbuild: the executable and the environment to run it in.
#[derive(Debug, Clone)]
pub struct Zigbuild {
    pub exe: PathBuf,
    /// `PATH` with the folder of `exe` first (so that cargo-zigbuild finds its zig).
    pub path: OsString,
    /// The Python with the `ziglang` package, when zig comes from PyPI.
    pub python: Option<PathBuf>,
    /// `cargo-zigbuild --version` and zig's version, for the build log.
    pub versions: String,
}

impl Zigbuild {
    /// `cargo-zigbuild zigbuild` with the environment set.
    pub fn command(&self) -> Command {
        let mut cmd = Command::new(&self.exe);
        cmd.arg("zigbuild").env("PATH", &self.path);
        if let Some(py) = &self.python {
            cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", py);
        }
        cmd
    }
}

fn first_line(cmd: &mut Command) -> Option<String> {
    let out = cmd.output().ok()?;
    out.status.success().then(|| {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .next()
            .unwrap_or("")
            .trim()
            .to_owned()
    })
}

/// cargo-zigbuild from the project's `.venv` (PyPI packages `cargo-zigbuild` and `ziglang`,
/// pinned in `python/requirements.txt`) or else from `PATH`, with a zig it can run; `Err` says
/// why there is none.
pub fn zigbuild(root: &Path) -> Result<Zigbuild, String> {
    zigbuild_in(root, &std::env::var_os("PATH").unwrap_or_default())
}

/// [`zigbuild`] with `path` as `PATH`.
pub fn zigbuild_in(root: &Path, path: &std::ffi::OsStr) -> Result<Zigbuild, String> {
    let venv_bin = root.join(".venv/bin");
    // The pinned one in .venv first.
    let candidates = [
        Some(venv_bin.join("cargo-zigbuild")),
        which_in(path, "cargo-zigbuild"),
    ];
    let Some(exe) = candidates.into_iter().flatten().find(|p| p.is_file()) else {
        return Err(
            "cargo-zigbuild not found on PATH or in .venv (python/requirements.txt pins it; `cargo fmu build` installs it into .venv)"
                .into(),
        );
    };
    let dir = exe.parent().expect("a file has a folder").to_path_buf();
    let path =
        std::env::join_paths(std::iter::once(dir.clone()).chain(std::env::split_paths(path)))
            .map_err(|e| format!("PATH: {e}"))?;
    let python = ["python3", "python"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.is_file());
    let zig_version = first_line(Command::new("zig").arg("version").env("PATH", &path))
        .or_else(|| {
            python.as_ref().and_then(|py| {
                first_line(Command::new(py).args(["-m", "ziglang", "version"]))
            })
        })
        .ok_or_else(|| {
            format!(
                "{} found, but no zig (neither `zig` on PATH nor the Python package ziglang beside it)",
                exe.display()
            )
        })?;
    let own = first_line(Command::new(&exe).arg("--version").env("PATH", &path))
        .ok_or_else(|| format!("{} --version failed", exe.display()))?;
    Ok(Zigbuild {
        exe,
        path,
        python,
        versions: format!("{own}, zig {zig_version}"),
    })
}

/// Which tool made a linux64 binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linux64Builder {
    Zigbuild,
    Cargo,
}

/// The folder cargo writes release binaries to for a platform and builder (both FMI versions:
/// their files have distinct names, [`crate::fmus::lib_name`]).
pub fn release_dir(root: &Path, platform: Platform, builder: Linux64Builder) -> PathBuf {
    let base = target_dir(root);
    match (platform, builder) {
        (Platform::Linux64, Linux64Builder::Zigbuild) => base.join(LINUX64_TRIPLE).join("release"),
        (Platform::Linux64, Linux64Builder::Cargo) => base.join("release"),
        (p, _) => base.join(p.triple()).join("release"),
    }
}

/// The file cargo writes for the cdylib of model `id`, FMI version `fmi`.
pub fn built_binary(
    root: &Path,
    fmi: Fmi,
    platform: Platform,
    builder: Linux64Builder,
    id: &str,
) -> PathBuf {
    let lib = crate::fmus::lib_name(fmi, id);
    let name = match platform {
        Platform::Linux64 | Platform::Aarch64Linux => format!("lib{lib}.so"),
        Platform::Win64 => format!("{lib}.dll"),
        Platform::Darwin64 | Platform::Aarch64Darwin => format!("lib{lib}.dylib"),
    };
    release_dir(root, platform, builder).join(name)
}

// ----- checks of built binaries ----------------------------------------------------------------

/// The DLLs a PE binary imports, with the functions imported from each, in file order.
pub fn pe_imports(binary: &[u8]) -> Result<Vec<(String, Vec<String>)>, String> {
    let file = object::File::parse(binary).map_err(|e| format!("not an object file: {e}"))?;
    if file.format() != object::BinaryFormat::Pe {
        return Err("not a PE binary".into());
    }
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for import in file
        .imports()
        .map_err(|e| format!("reading imports: {e}"))?
    {
        let lib = String::from_utf8_lossy(import.library()).into_owned();
        let name = String::from_utf8_lossy(import.name()).into_owned();
        match out.iter_mut().find(|(l, _)| *l == lib) {
            Some((_, names)) => names.push(name),
            None => out.push((lib, vec![name])),
        }
    }
    Ok(out)
}

/// Whether a win64 binary may import `dll` (see [`WIN64_ALLOWED_IMPORTS`]).
pub fn is_allowed_win64_import(dll: &str) -> bool {
    let lower = dll.to_ascii_lowercase();
    lower.starts_with("api-ms-win-core-") || WIN64_ALLOWED_IMPORTS.contains(&lower.as_str())
}

/// `Ok` when a win64 binary imports only system DLLs.
pub fn check_win64_imports(binary: &[u8]) -> Result<(), String> {
    let imports = pe_imports(binary)?;
    let bad: Vec<&str> = imports
        .iter()
        .map(|(l, _)| l.as_str())
        .filter(|l| !is_allowed_win64_import(l))
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "imports DLLs that are not part of Windows: {bad:?} (link them statically)"
        ))
    }
}

/// What an ELF shared library needs from the libraries it links: (library, version) of every
/// `.gnu.version_r` entry, e.g. ("libc.so.6", "GLIBC_2.14").
pub fn elf_version_requirements(binary: &[u8]) -> Result<Vec<(String, String)>, String> {
    let elf = ElfFile64::<Endianness>::parse(binary).map_err(|e| format!("not ELF64: {e}"))?;
    let endian = elf.endian();
    let mut out = Vec::new();
    let sections = elf.elf_section_table();
    if let Some((mut needs, link)) = sections
        .gnu_verneed(endian, binary)
        .map_err(|e| format!(".gnu.version_r: {e}"))?
    {
        let strings = sections
            .strings(endian, binary, link)
            .map_err(|e| format!(".gnu.version_r strings: {e}"))?;
        while let Some((need, mut auxes)) =
            needs.next().map_err(|e| format!(".gnu.version_r: {e}"))?
        {
            let file = need
                .file(endian, strings)
                .map_err(|e| format!(".gnu.version_r file: {e}"))?;
            while let Some(aux) = auxes.next().map_err(|e| format!(".gnu.version_r: {e}"))? {
                let name = aux
                    .name(endian, strings)
                    .map_err(|e| format!(".gnu.version_r name: {e}"))?;
                out.push((
                    String::from_utf8_lossy(file).into_owned(),
                    String::from_utf8_lossy(name).into_owned(),
                ));
            }
        }
    }
    Ok(out)
}

/// The undefined dynamic symbols of an ELF shared library: (name, version or "", weak).
pub fn elf_undefined_symbols(binary: &[u8]) -> Result<Vec<(String, String, bool)>, String> {
    let elf = ElfFile64::<Endianness>::parse(binary).map_err(|e| format!("not ELF64: {e}"))?;
    let endian = elf.endian();
    let sections = elf.elf_section_table();
    let versions = sections
        .versions(endian, binary)
        .map_err(|e| format!("symbol versions: {e}"))?;
    let symbols = sections
        .symbols(endian, binary, elf::SHT_DYNSYM)
        .map_err(|e| format!(".dynsym: {e}"))?;
    let mut out = Vec::new();
    for (i, sym) in symbols.iter().enumerate().skip(1) {
        if sym.st_shndx(endian) != elf::SHN_UNDEF {
            continue;
        }
        let name = sym
            .name(endian, symbols.strings())
            .map_err(|e| format!(".dynsym name: {e}"))?;
        let version = match &versions {
            Some(v) => v
                .version(v.version_index(endian, SymbolIndex(i)))
                .map_err(|e| format!("symbol version: {e}"))?
                .map(|v| String::from_utf8_lossy(v.name()).into_owned())
                .unwrap_or_default(),
            None => String::new(),
        };
        out.push((
            String::from_utf8_lossy(name).into_owned(),
            version,
            sym.st_bind() == elf::STB_WEAK,
        ));
    }
    Ok(out)
}

/// "GLIBC_2.17" -> (2, 17); `None` for other version names.
pub fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let rest = name.strip_prefix("GLIBC_")?;
    let mut parts = rest.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next().map_or(Some(0), |m| m.parse().ok())?;
    Some((major, minor))
}

/// The newest glibc version an ELF binary requires.
pub fn newest_glibc(binary: &[u8]) -> Result<Option<(u32, u32)>, String> {
    Ok(elf_version_requirements(binary)?
        .iter()
        .filter_map(|(_, v)| glibc_version(v))
        .max())
}

/// `Ok` when the binary loads on glibc [`GLIBC_FLOOR`]: no version requirement above it and
/// no strong undefined symbol without a version (that would bind to whatever the running
/// glibc has, or fail to load where it has none).
pub fn check_glibc_floor(binary: &[u8]) -> Result<(), String> {
    let too_new: Vec<String> = elf_version_requirements(binary)?
        .into_iter()
        .filter(|(_, v)| glibc_version(v).is_some_and(|g| g > GLIBC_FLOOR))
        .map(|(l, v)| format!("{v} ({l})"))
        .collect();
    let unversioned: Vec<String> = elf_undefined_symbols(binary)?
        .into_iter()
        .filter(|(_, version, weak)| version.is_empty() && !weak)
        .map(|(n, _, _)| n)
        .collect();
    if too_new.is_empty() && unversioned.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "needs more than glibc {}.{}: versions {too_new:?}, unversioned strong imports {unversioned:?}",
            GLIBC_FLOOR.0, GLIBC_FLOOR.1
        ))
    }
}

/// The C library's elementary functions (and their `f`/`l` variants) that no shipped binary may
/// import: the law's and the plant's come from `law/src/math.rs` (the `libm` crate compiled
/// in), so that every platform gives the same bits (issue 17); an import would mean that some
/// code calls the host's `f64::sin` & co. again. The exact ones (`ceil`, `floor`, `fabs`,
/// `fmod`, ...: IEEE 754 leaves them no rounding) and `sqrt` (correctly rounded everywhere)
/// are not listed.
pub const C_MATH_FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "sincos", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
    "asinh", "acosh", "atanh", "exp", "exp2", "exp10", "expm1", "log", "log2", "log10", "log1p",
    "pow", "hypot", "_hypot", "cbrt", "erf", "erfc", "tgamma", "lgamma",
];

/// The functions a binary imports (ELF: undefined dynamic symbols; PE: the import tables;
/// Mach-O: the bound symbols, without their leading underscore).
pub fn imported_functions(binary: &[u8]) -> Result<Vec<String>, String> {
    let file = object::File::parse(binary).map_err(|e| format!("not an object file: {e}"))?;
    let macho = file.format() == object::BinaryFormat::MachO;
    let mut out = Vec::new();
    for import in file
        .imports()
        .map_err(|e| format!("reading imports: {e}"))?
    {
        let name = String::from_utf8_lossy(import.name());
        let name = if macho {
            name.strip_prefix('_').unwrap_or(&name).to_owned()
        } else {
            name.into_owned()
        };
        out.push(name);
    }
    Ok(out)
}

/// Those of `names` that are one of [`C_MATH_FUNCTIONS`] or its `f`/`l` variant.
pub fn c_math_among(names: &[String]) -> Vec<String> {
    names
        .iter()
        .filter(|n| {
            let base = n
                .strip_suffix(['f', 'l'])
                .filter(|b| C_MATH_FUNCTIONS.contains(b));
            C_MATH_FUNCTIONS.contains(&n.as_str()) || base.is_some()
        })
        .cloned()
        .collect()
}

/// `Ok` when a binary imports none of [`C_MATH_FUNCTIONS`] (nor a `f`/`l` variant).
pub fn check_no_c_math(binary: &[u8]) -> Result<(), String> {
    let bad = c_math_among(&imported_functions(binary)?);
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "imports the C library's math functions {bad:?}: the models' elementary functions must come from law/src/math.rs (the same bits on every platform)"
        ))
    }
}

/// The libraries a macOS binary may load: parts of every macOS (the C library and system
/// calls; libiconv, which Rust's `libc` crate links on Apple targets). Anything else fails.
pub const DARWIN_ALLOWED_DYLIBS: &[&str] =
    &["/usr/lib/libSystem.B.dylib", "/usr/lib/libiconv.2.dylib"];

/// The dylibs a Mach-O binary loads (LC_LOAD_DYLIB and its weak / re-export variants).
pub fn macho_dylibs(binary: &[u8]) -> Result<Vec<String>, String> {
    use object::read::macho::{MachHeader, MachOFile64};
    let file =
        MachOFile64::<Endianness>::parse(binary).map_err(|e| format!("not Mach-O 64: {e}"))?;
    let endian = file.endian();
    let mut commands = file
        .macho_header()
        .load_commands(endian, binary, 0)
        .map_err(|e| format!("load commands: {e}"))?;
    let mut out = Vec::new();
    while let Some(cmd) = commands.next().map_err(|e| format!("load command: {e}"))? {
        if let Ok(object::read::macho::LoadCommandVariant::Dylib(d)) = cmd.variant() {
            if cmd.cmd() == object::macho::LC_ID_DYLIB {
                continue; // the library's own install name
            }
            let name = cmd
                .string(endian, d.dylib.name)
                .map_err(|e| format!("dylib name: {e}"))?;
            out.push(String::from_utf8_lossy(name).into_owned());
        }
    }
    Ok(out)
}

/// `Ok` when a macOS binary loads only system libraries ([`DARWIN_ALLOWED_DYLIBS`]).
pub fn check_darwin_imports(binary: &[u8]) -> Result<(), String> {
    let bad: Vec<String> = macho_dylibs(binary)?
        .into_iter()
        .filter(|d| !DARWIN_ALLOWED_DYLIBS.contains(&d.as_str()))
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "loads libraries that are not part of macOS: {bad:?}"
        ))
    }
}

/// Every check a binary of FMI version `fmi` and `platform` must pass to be shipped: its
/// exports, no C math import, its imports (win64, darwin) and the glibc floor (aarch64-linux
/// always, zig-linked) (a zigbuild linux64 binary; a native
/// build was asked for with `--native` and needs what it needs, which the FMU then says).
pub fn check_binary(
    binary: &[u8],
    fmi: Fmi,
    model_exchange: bool,
    platform: Platform,
    builder: Linux64Builder,
) -> Result<(), String> {
    if platform.is_darwin() {
        crate::symbols::check_exports_besides(
            binary,
            fmi,
            model_exchange,
            crate::symbols::is_darwin_extra_export,
        )?;
    } else {
        crate::symbols::check_exports(binary, fmi, model_exchange)?;
    }
    check_no_c_math(binary)?;
    match (platform, builder) {
        (Platform::Win64, _) => check_win64_imports(binary),
        (Platform::Linux64, Linux64Builder::Zigbuild) | (Platform::Aarch64Linux, _) => {
            check_glibc_floor(binary)
        }
        (Platform::Linux64, Linux64Builder::Cargo) => Ok(()),
        (Platform::Darwin64 | Platform::Aarch64Darwin, _) => check_darwin_imports(binary),
    }
}
