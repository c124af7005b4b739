//! `hoverload-engine replay TRACE RESULTS RECORDS`: the native engine's calls of a Python run,
//! made again by this process (issue 17 point 2: campaign rows on a Windows worker equal a Linux
//! one's; tests/python/test_windows_rows.py).
//!
//! The Python side of the native engine (`hoverload.engines.native`) drives the extension module's
//! `Fmu` and `Flight` call by call; `hoverload.engines.trace` records those calls (every argument,
//! floats as their bits) into TRACE, one call a line, and what each returned. This binary makes
//! the same calls through the same engine code (`engine::abi`, `engine::closed_loop::fly`) on
//! the FMU binary of the platform it was built for (a trace names the extracted FMU's binary of
//! the recording platform; `binaries/linux64` becomes `binaries/win64` in a Windows build), and
//! writes what each call returned to RESULTS in the recorder's format and every flown row to
//! RECORDS (f64 little-endian). Each call's arguments are those the Python side computed from the
//! previous calls' results; so when every result here equals the recorded one, the Python side
//! on this platform would have made the same calls, and its record and row are these.
//!
//! Trace lines: `<op> <args...>`, tokens separated by one space; strings as the hex of their
//! UTF-8 bytes, floats as the 16 hex digits of their bits, lists as their length then items.

use hoverload_engine::closed_loop::{self, Port, Schedule, Scratch, Wiring};
use hoverload_engine::{Instance, Library, Version};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 || args[1] != "replay" {
        eprintln!("usage: hoverload-engine replay TRACE RESULTS RECORDS");
        std::process::exit(2);
    }
    if let Err(why) = replay(&args[2], &args[3], &args[4]) {
        eprintln!("hoverload-engine replay: {why}");
        std::process::exit(1);
    }
}

/// The tokens of one trace line, read in order.
struct Tokens<'a> {
    it: std::str::SplitWhitespace<'a>,
    line: usize,
}

impl Tokens<'_> {
    fn next(&mut self) -> Result<&str, String> {
        self.it
            .next()
            .ok_or_else(|| format!("line {}: too few fields", self.line))
    }
    fn int<T: std::str::FromStr>(&mut self) -> Result<T, String> {
        let line = self.line;
        let t = self.next()?;
        t.parse()
            .map_err(|_| format!("line {line}: {t:?} is not an integer"))
    }
    fn float(&mut self) -> Result<f64, String> {
        let line = self.line;
        let t = self.next()?;
        u64::from_str_radix(t, 16)
            .map(f64::from_bits)
            .map_err(|_| format!("line {line}: {t:?} is not a float's bits"))
    }
    fn string(&mut self) -> Result<String, String> {
        let line = self.line;
        let t = self.next()?;
        let bytes = (0..t.len() / 2)
            .map(|i| u8::from_str_radix(t.get(2 * i..2 * i + 2).unwrap_or("x"), 16))
            .collect::<Result<Vec<u8>, _>>()
            .map_err(|_| format!("line {line}: {t:?} is not hex"))?;
        String::from_utf8(bytes).map_err(|_| format!("line {line}: not UTF-8"))
    }
    fn bool(&mut self) -> Result<bool, String> {
        Ok(self.int::<u8>()? != 0)
    }
    fn list<T>(
        &mut self,
        mut item: impl FnMut(&mut Self) -> Result<T, String>,
    ) -> Result<Vec<T>, String> {
        let n: usize = self.int()?;
        (0..n).map(|_| item(self)).collect()
    }
    fn floats(&mut self) -> Result<Vec<f64>, String> {
        self.list(|t| t.float())
    }
    fn port(&mut self) -> Result<Port, String> {
        Ok(Port {
            vrs: self.list(|t| t.int())?,
            cols: self.list(|t| t.int())?,
        })
    }
}

fn hex(s: &str) -> String {
    s.bytes().map(|b| format!("{b:02x}")).collect()
}

fn bits(out: &mut String, values: &[f64]) {
    let _ = write!(out, " {}", values.len());
    for v in values {
        let _ = write!(out, " {:016x}", v.to_bits());
    }
}

/// The recorded binary's path on this platform: the platform folder of a Windows build, an
/// absolute path on wine's drive Z: (the host's root).
fn binary_here(recorded: &str) -> PathBuf {
    if !cfg!(windows) {
        return PathBuf::from(recorded);
    }
    let mut path = recorded
        .replace("/binaries/linux64/", "/binaries/win64/")
        .replace("/binaries/x86_64-linux/", "/binaries/x86_64-windows/");
    if let Some(stem) = path.strip_suffix(".so") {
        path = format!("{stem}.dll");
    }
    if path.starts_with('/') {
        path = format!("Z:{}", path.replace('/', "\\"));
    }
    PathBuf::from(path)
}

struct Flight {
    wiring: Wiring,
    schedule: Schedule,
    scratch: Scratch,
    row: Vec<f64>,
}

fn replay(trace: &str, results: &str, records: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(trace).map_err(|e| format!("{trace}: {e}"))?;
    let mut fmus: Vec<Instance> = Vec::new();
    let mut flights: Vec<Flight> = Vec::new();
    let mut out = String::new();
    let mut rec = std::io::BufWriter::new(
        std::fs::File::create(records).map_err(|e| format!("{records}: {e}"))?,
    );
    for (i, line) in text.lines().enumerate() {
        let mut t = Tokens {
            it: line.split_whitespace(),
            line: i + 1,
        };
        let op = t.next()?.to_string();
        if op == "load" {
            let version = match t.int::<u8>()? {
                2 => Version::V2,
                3 => Version::V3,
                v => return Err(format!("line {}: FMI version {v}", i + 1)),
            };
            let path = binary_here(&t.string()?);
            eprintln!("hoverload-engine replay: loading {}", path.display());
            let lib = Library::load(&path, version)?;
            fmus.push(Instance::new(lib));
            let _ = writeln!(out, "load");
            continue;
        }
        if op == "flight" {
            let width: usize = t.int()?;
            let wiring = Wiring {
                width,
                controller_inputs: t.port()?,
                controller_real_outputs: t.port()?,
                controller_bool_outputs: t.port()?,
                plant_inputs: t.port()?,
                plant_outputs: t.port()?,
                z: t.int()?,
                vz: t.int()?,
                z_meas: t.int()?,
                vz_meas: t.int()?,
                z_ref: t.int()?,
            };
            wiring.check()?;
            let schedule = Schedule {
                ts: t.floats()?,
                hs: t.floats()?,
                z_ref: t.floats()?,
                nz: t.floats()?,
                nv: t.floats()?,
            };
            schedule.check()?;
            flights.push(Flight {
                scratch: Scratch::new(&wiring),
                row: vec![0.0; width],
                wiring,
                schedule,
            });
            let _ = writeln!(out, "flight");
            continue;
        }
        let id: usize = t.int()?;
        if op == "set_row" || op == "fly" {
            let f = flights
                .get_mut(id)
                .ok_or_else(|| format!("line {}: no flight {id}", i + 1))?;
            if op == "set_row" {
                f.row = t.floats()?;
                let _ = writeln!(out, "set_row");
                continue;
            }
            let (c, p, k0, k1): (usize, usize, usize, usize) =
                (t.int()?, t.int()?, t.int()?, t.int()?);
            if c == p || c >= fmus.len() || p >= fmus.len() || k0 > k1 || k1 > f.schedule.steps() {
                return Err(format!("line {}: fly {c} {p} {k0} {k1} refused", i + 1));
            }
            let mut chunk = vec![0.0; (k1 - k0) * f.wiring.width];
            let (lo, hi) = fmus.split_at_mut(c.max(p));
            let (ci, pi) = if c < p {
                (&mut lo[c], &mut hi[0])
            } else {
                (&mut hi[0], &mut lo[p])
            };
            let result = closed_loop::fly(
                ci,
                pi,
                &f.wiring,
                &f.schedule,
                &mut f.scratch,
                &mut f.row,
                &mut chunk,
                k0,
                k1,
            );
            for v in &chunk {
                rec.write_all(&v.to_le_bytes())
                    .map_err(|e| format!("{records}: {e}"))?;
            }
            match result {
                Ok(_) => {
                    let _ = writeln!(out, "fly none");
                }
                Err(e) => {
                    let _ = writeln!(out, "fly {} {:?} {:?} {}", e.k, e.who, e.call, e.status);
                }
            }
            continue;
        }
        let fmu = fmus
            .get_mut(id)
            .ok_or_else(|| format!("line {}: no FMU {id}", i + 1))?;
        let result = match op.as_str() {
            "instantiate" => {
                let (name, token, resources) = (t.string()?, t.string()?, t.string()?);
                let (visible, logging) = (t.bool()?, t.bool()?);
                match fmu.instantiate(&name, &token, &resources, visible, logging) {
                    Ok(()) => "none".to_string(),
                    Err(why) => hex(&why),
                }
            }
            "set_debug_logging" => {
                let on = t.bool()?;
                fmu.set_debug_logging(on, &t.list(|t| t.string())?)
                    .to_string()
            }
            "enter_initialization" => {
                let start = t.float()?;
                let stop = match t.next()? {
                    "none" => None,
                    b => Some(f64::from_bits(
                        u64::from_str_radix(b, 16).map_err(|_| format!("line {}: stop", i + 1))?,
                    )),
                };
                match fmu.enter_initialization(start, stop) {
                    Ok(()) => "none".to_string(),
                    Err((call, status)) => format!("{call} {status}"),
                }
            }
            "exit_initialization" => fmu.exit_initialization().to_string(),
            "reset" => fmu.reset().to_string(),
            "terminate" => fmu.terminate().to_string(),
            "free_instance" => {
                fmu.free_instance();
                "none".to_string()
            }
            "clear_log" => {
                fmu.log().clear();
                "none".to_string()
            }
            "log" => {
                let mut s = String::new();
                let lines = fmu.log().lines();
                let _ = write!(s, "{}", lines.len());
                for (status, category, message) in lines {
                    let _ = write!(s, " {status} {} {}", hex(&category), hex(&message));
                }
                s
            }
            "set_real" => {
                let vrs: Vec<u32> = t.list(|t| t.int())?;
                let values = t.floats()?;
                if vrs.len() != values.len() {
                    return Err(format!("line {}: set_real lengths", i + 1));
                }
                fmu.set_real(&vrs, &values).to_string()
            }
            "get_real" | "get_boolean" => {
                let vrs: Vec<u32> = t.list(|t| t.int())?;
                let mut values = vec![0.0; vrs.len()];
                let status = if op == "get_real" {
                    fmu.get_real(&vrs, &mut values)
                } else {
                    fmu.get_boolean(&vrs, &mut values)
                };
                let mut s = status.to_string();
                bits(&mut s, &values);
                s
            }
            "set_integer" => {
                let vr = t.int()?;
                fmu.set_integer(vr, t.int()?).to_string()
            }
            "set_int64" => {
                let vr = t.int()?;
                fmu.set_int64(vr, t.int()?).to_string()
            }
            "set_boolean" => {
                let vr = t.int()?;
                fmu.set_boolean(vr, t.bool()?).to_string()
            }
            "set_string" => {
                let vr = t.int()?;
                fmu.set_string(vr, &t.string()?).to_string()
            }
            other => return Err(format!("line {}: unknown call {other:?}", i + 1)),
        };
        let _ = writeln!(out, "{op} {result}");
    }
    rec.flush().map_err(|e| format!("{records}: {e}"))?;
    std::fs::write(results, out).map_err(|e| format!("{results}: {e}"))
}
