//! FMU states (version-free): the in-memory copy behind `fmi2FMUstate` / `fmi3FMUState`, and
//! its explicit byte format.
//!
//! Byte format, version 1 (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `HVLSTATE` |
//! | 2 | format version (1) |
//! | 2 | FMI layer that wrote it: 0 for FMI 2.0 (the reserved 0 of the first release), 3 for FMI 3.0 |
//! | 4 | total length in bytes, checksum included |
//! | 4 + n | GUID of the model (length, UTF-8 bytes) |
//! | 1 + 1 | the layer's state-machine phase, flags (bit 0: outputs stale, bit 1: terminate requested, bit 2: a Model Exchange instance) |
//! | 8 × 3 | time, last successful time, start time (f64 bits) |
//! | ... | every table variable in table order: Real f64, Integer/Enumeration i32, Boolean u8, String u32 length + bytes |
//! | ... | the model's hidden state ([`crate::core::Model::write_hidden`]; its layout belongs to the GUID above: a model that changes it changes its GUID, so an older state is refused as foreign) |
//! | 4 | CRC-32 (IEEE) of all preceding bytes |
//!
//! Foreign, truncated, corrupted or older bytes are refused; nothing is applied unless the whole
//! buffer decodes.
#![forbid(unsafe_code)]

use crate::core::Model;
use crate::core::variables::{Causality, Kind};

pub const MAGIC: &[u8; 8] = b"HVLSTATE";
pub const FORMAT_VERSION: u16 = 1;

/// The state-machine phase of an FMI layer, as stored in an FMU state.
pub trait LayerPhase: Copy + 'static {
    /// The layer tag of the byte format (0: FMI 2.0, 3: FMI 3.0).
    const LAYER: u16;
    fn code(self) -> u8;
    fn from_code(code: u8) -> Option<Self>;
}

/// Everything needed to continue a simulation from a point: the model (variables and hidden
/// state), the core's own state and the layer's phase `P`. Plain data: cloning it is the
/// in-memory FMU state.
#[derive(Clone)]
pub struct Snapshot<M, P> {
    pub phase: P,
    pub outputs_stale: bool,
    pub terminate_requested: bool,
    /// Taken from a Model Exchange instance (only such an instance may continue from it).
    pub model_exchange: bool,
    pub time: f64,
    pub last_successful_time: f64,
    pub start_time: f64,
    pub model: M,
}

/// Appends fixed-width little-endian values to a byte buffer.
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new(buf: Vec<u8>) -> Self {
        StateWriter { buf }
    }
    #[inline(always)]
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    #[inline(always)]
    pub fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    #[inline(always)]
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    #[inline(always)]
    pub fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    #[inline(always)]
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    #[inline(always)]
    pub fn bool(&mut self, v: bool) {
        self.buf.push(v as u8);
    }
    #[inline(always)]
    pub fn bytes(&mut self, v: &[u8]) {
        self.u32(v.len() as u32);
        self.buf.extend_from_slice(v);
    }
    pub fn into_inner(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads what [`StateWriter`] wrote; every read checks the remaining length.
pub struct StateReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        StateReader { data, pos: 0 }
    }
    #[inline(always)]
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        match end {
            Some(end) => {
                let s = &self.data[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(self.truncated(n)),
        }
    }
    #[cold]
    #[inline(never)]
    fn truncated(&self, n: usize) -> String {
        format!("truncated at byte {} (needed {} more)", self.pos, n)
    }
    #[inline(always)]
    pub fn f64(&mut self) -> Result<f64, String> {
        let b = self.take(8)?;
        Ok(f64::from_bits(u64::from_le_bytes(
            b.try_into().expect("8 bytes"),
        )))
    }
    #[inline(always)]
    pub fn i32(&mut self) -> Result<i32, String> {
        let b = self.take(4)?;
        Ok(i32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    #[inline(always)]
    pub fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    #[inline(always)]
    pub fn u16(&mut self) -> Result<u16, String> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes(b.try_into().expect("2 bytes")))
    }
    #[inline(always)]
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    #[inline(always)]
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid boolean byte {b}")),
        }
    }
    #[inline(always)]
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()? as usize;
        self.take(n)
    }
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

/// Encode a snapshot into `out` (cleared first). The buffer is reused, so repeated
/// serialization does not allocate once it is large enough.
pub fn encode<M: Model, P: LayerPhase>(snap: &Snapshot<M, P>, out: Vec<u8>) -> Vec<u8> {
    let mut buf = out;
    buf.clear();
    let mut w = StateWriter::new(buf);
    for b in MAGIC {
        w.u8(*b);
    }
    w.u16(FORMAT_VERSION);
    w.u16(P::LAYER);
    w.u32(0); // total length, patched below
    w.bytes(M::INFO.guid.as_bytes());
    w.u8(snap.phase.code());
    w.u8(snap.outputs_stale as u8
        | (snap.terminate_requested as u8) << 1
        | (snap.model_exchange as u8) << 2);
    w.f64(snap.time);
    w.f64(snap.last_successful_time);
    w.f64(snap.start_time);
    let mut model = snap.model.clone();
    for v in M::variables() {
        match &v.kind {
            Kind::Real { access, .. } => w.f64(*access(&mut model)),
            Kind::Integer { access, .. } | Kind::Enumeration { access, .. } => {
                w.i32(*access(&mut model))
            }
            Kind::Boolean { access, .. } => w.bool(*access(&mut model)),
            Kind::String { access, .. } => w.bytes(access(&mut model).as_bytes()),
        }
    }
    snap.model.write_hidden(&mut w);
    let mut buf = w.into_inner();
    let total = (buf.len() + 4) as u32;
    buf[12..16].copy_from_slice(&total.to_le_bytes());
    let crc = crc32fast::hash(&buf);
    buf.extend_from_slice(&crc.to_le_bytes());
    buf
}

/// Decode bytes written by [`encode`] for the same model. Every check that can fail is made
/// before a value is trusted: length, checksum, magic, version, GUID, phase, ranges.
pub fn decode<M: Model, P: LayerPhase>(data: &[u8]) -> Result<Snapshot<M, P>, String> {
    if data.len() < 20 {
        return Err(format!("{} bytes are too few for an FMU state", data.len()));
    }
    if &data[..8] != MAGIC {
        return Err("not an FMU state of this FMU (bad magic)".into());
    }
    let mut r = StateReader::new(&data[8..]);
    let version = r.u16()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version} is not supported (this FMU reads version {FORMAT_VERSION})"
        ));
    }
    let layer = r.u16()?;
    let total = r.u32()? as usize;
    if total != data.len() {
        return Err(format!(
            "length {} does not match the recorded length {}",
            data.len(),
            total
        ));
    }
    let (body, crc) = data.split_at(data.len() - 4);
    let crc = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
    if crc32fast::hash(body) != crc {
        return Err("checksum mismatch: the bytes are corrupted".into());
    }
    if layer != P::LAYER {
        return Err(format!(
            "state written by the FMI {} layer of this FMU, not by this one (FMI {})",
            if layer == 0 { 2 } else { layer },
            if P::LAYER == 0 { 2 } else { P::LAYER }
        ));
    }
    let mut r = StateReader::new(&body[16..]);
    let guid = r.bytes()?;
    if guid != M::INFO.guid.as_bytes() {
        return Err(format!(
            "state belongs to another model (GUID {})",
            String::from_utf8_lossy(guid)
        ));
    }
    let phase_byte = r.u8()?;
    let phase = P::from_code(phase_byte).ok_or_else(|| format!("invalid phase {phase_byte}"))?;
    let flags = r.u8()?;
    let mut snap = Snapshot {
        phase,
        outputs_stale: flags & 1 != 0,
        terminate_requested: flags & 2 != 0,
        model_exchange: flags & 4 != 0,
        time: r.f64()?,
        last_successful_time: r.f64()?,
        start_time: r.f64()?,
        model: M::default(),
    };
    for (what, t) in [
        ("time", snap.time),
        ("last successful time", snap.last_successful_time),
        ("start time", snap.start_time),
    ] {
        if !t.is_finite() {
            return Err(format!("{what} {t} is not finite"));
        }
    }
    for v in M::variables() {
        match &v.kind {
            Kind::Real {
                access, min, max, ..
            } => {
                let x = r.f64()?;
                // The calculated variables (outputs, locals) of a Model Exchange instance follow
                // the importer's states: a derivative can overflow for finite states (reported
                // as Discard by the evaluation); they are kept as the instance held them.
                // Otherwise every Real is finite, and inputs and parameters inside their range.
                let calculated = matches!(v.causality, Causality::Output | Causality::Local);
                let valid = (calculated && snap.model_exchange)
                    || (x.is_finite() && (calculated || (*min <= x && x <= *max)));
                if !valid {
                    return Err(format!("{}: {x} is not a valid value", v.name));
                }
                *access(&mut snap.model) = x;
            }
            Kind::Integer {
                access, min, max, ..
            } => {
                let x = r.i32()?;
                if x < *min || x > *max {
                    return Err(format!("{}: {x} outside [{min}, {max}]", v.name));
                }
                *access(&mut snap.model) = x;
            }
            Kind::Enumeration {
                access,
                declared_type,
                ..
            } => {
                let x = r.i32()?;
                if !declared_type.contains(x) {
                    return Err(format!(
                        "{}: {} is no item of {}",
                        v.name, x, declared_type.name
                    ));
                }
                *access(&mut snap.model) = x;
            }
            Kind::Boolean { access, .. } => *access(&mut snap.model) = r.bool()?,
            Kind::String { access, .. } => {
                let s = std::str::from_utf8(r.bytes()?).map_err(|e| format!("{}: {e}", v.name))?;
                *access(&mut snap.model) = s.to_owned();
            }
        }
    }
    snap.model.read_hidden(&mut r)?;
    if r.remaining() != 0 {
        return Err(format!(
            "{} unexpected bytes after the model state",
            r.remaining()
        ));
    }
    Ok(snap)
}
