//! The Python extension module `hoverload_engine`: the native engine (`hoverload-engine`) as two
//! classes the Python side of `hoverload.engine.native` drives.
//!
//! - `Fmu`: one FMU binary and its instance, every lifecycle call returning the FMI status as the
//!   C function did (the Python side turns a status into the same `FMIError` the fmpy engine
//!   raises), and the FMU's log;
//! - `Flight`: one flight's wiring (row columns and value references), schedule (grid, steps,
//!   reference, noise, drawn in Python) and row; `fly(controller, plant, out, k0, k1)` flies steps
//!   `k0..k1` without the GIL and copies their rows into `out` (a view into the record buffer);
//!   `fly_watched` does the same in chunks and stops after the first chunk with a row the
//!   divergence watch could stop the run for (`closed_loop::Suspect`);
//! - `write_csv`: a record's CSV, the bytes of the harness's Python writer (`engine::csv`);
//!   `floor` is the benchmark's floor (the same FMU calls, nothing of the master).
//!
//! No `unsafe` here: buffers are read and written through PyO3's safe copies.

use engine::closed_loop::{self, Call, Failure, Port, Schedule, Scratch, Suspect, Who, Wiring};
use engine::{Instance, Library, Version};
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PySlice;
use std::cell::RefCell;
use std::path::PathBuf;

thread_local! {
    /// The rows buffer of the last flight dropped on this thread, for the next one: a campaign
    /// worker's runs then write into memory already mapped (8 MB for 45 s at 1 ms) instead of
    /// faulting in a new allocation for every run.
    static SPARE_CHUNK: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// One FMU binary and its instance (see the module comment).
#[pyclass(module = "hoverload_engine")]
struct Fmu {
    inst: Instance,
}

fn version_of(v: u8) -> PyResult<Version> {
    match v {
        2 => Ok(Version::V2),
        3 => Ok(Version::V3),
        _ => Err(PyValueError::new_err(format!(
            "FMI version {v}: expected 2 or 3"
        ))),
    }
}

#[pymethods]
impl Fmu {
    /// Load the binary `path` of FMI `version` (2 or 3); OSError names what failed.
    #[new]
    fn new(path: PathBuf, version: u8) -> PyResult<Self> {
        let lib = Library::load(&path, version_of(version)?).map_err(PyOSError::new_err)?;
        Ok(Fmu {
            inst: Instance::new(lib),
        })
    }

    /// The FMI version (2 or 3).
    #[getter]
    fn version(&self) -> u8 {
        match self.inst.version() {
            Version::V2 => 2,
            Version::V3 => 3,
        }
    }

    #[getter]
    fn instantiated(&self) -> bool {
        self.inst.instantiated()
    }

    /// Create the instance; None, or why not (the FMU returned NULL).
    fn instantiate(
        &mut self,
        name: &str,
        token: &str,
        resources: &str,
        visible: bool,
        logging_on: bool,
    ) -> Option<String> {
        self.inst
            .instantiate(name, token, resources, visible, logging_on)
            .err()
    }

    fn set_debug_logging(&mut self, on: bool, categories: Vec<String>) -> i32 {
        self.inst.set_debug_logging(on, &categories)
    }

    /// None, or `(function, status)` of the call that failed.
    #[pyo3(signature = (start, stop=None))]
    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
    ) -> Option<(&'static str, i32)> {
        self.inst.enter_initialization(start, stop).err()
    }

    fn exit_initialization(&mut self) -> i32 {
        self.inst.exit_initialization()
    }

    fn reset(&mut self) -> i32 {
        self.inst.reset()
    }

    fn terminate(&mut self) -> i32 {
        self.inst.terminate()
    }

    fn free_instance(&mut self) {
        self.inst.free_instance()
    }

    fn set_real(&mut self, vrs: Vec<u32>, values: Vec<f64>) -> PyResult<i32> {
        if vrs.len() != values.len() {
            return Err(PyValueError::new_err("as many values as value references"));
        }
        Ok(self.inst.set_real(&vrs, &values))
    }

    /// `(status, values)`.
    fn get_real(&mut self, vrs: Vec<u32>) -> (i32, Vec<f64>) {
        let mut values = vec![0.0; vrs.len()];
        (self.inst.get_real(&vrs, &mut values), values)
    }

    /// `(status, values)`, each 0.0 / 1.0 as the row holds it.
    fn get_boolean(&mut self, vrs: Vec<u32>) -> (i32, Vec<f64>) {
        let mut values = vec![0.0; vrs.len()];
        (self.inst.get_boolean(&vrs, &mut values), values)
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> i32 {
        self.inst.set_integer(vr, value)
    }

    fn set_int64(&mut self, vr: u32, value: i64) -> i32 {
        self.inst.set_int64(vr, value)
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> i32 {
        self.inst.set_boolean(vr, value)
    }

    fn set_string(&mut self, vr: u32, value: &str) -> i32 {
        self.inst.set_string(vr, value)
    }

    /// The FMU's messages kept, `(status, category, message)`, oldest first.
    fn log(&self) -> Vec<(i32, String, String)> {
        self.inst.log().lines()
    }

    fn clear_log(&self) {
        self.inst.log().clear()
    }
}

fn floats(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let buf = PyBuffer::<f64>::get(obj)
        .map_err(|e| PyValueError::new_err(format!("{what}: a float64 buffer expected ({e})")))?;
    buf.to_vec(py)
}

fn port((vrs, cols): (Vec<u32>, Vec<usize>)) -> Port {
    Port { vrs, cols }
}

fn failure_tuple(f: Failure) -> (usize, &'static str, &'static str, i32) {
    let who = match f.who {
        Who::Controller => "controller",
        Who::Plant => "plant",
    };
    let call = match f.call {
        Call::SetReal => "set_real",
        Call::DoStep => "do_step",
        Call::GetReal => "get_real",
        Call::GetBoolean => "get_boolean",
    };
    (f.k, who, call, f.status)
}

type PortArg = (Vec<u32>, Vec<usize>);
type FailureTuple = (usize, &'static str, &'static str, i32);

/// One flight (see the module comment).
#[pyclass(module = "hoverload_engine")]
struct Flight {
    wiring: Wiring,
    schedule: Schedule,
    scratch: Scratch,
    row: Vec<f64>,
    chunk: Vec<f64>,
}

impl Flight {
    /// `out` as the writable float64 buffer of the rows `k0..k1`, the scratch chunk sized for them.
    fn out_buffer(
        &mut self,
        out: &Bound<'_, PyAny>,
        k0: usize,
        k1: usize,
    ) -> PyResult<PyBuffer<f64>> {
        if k0 > k1 || k1 > self.schedule.steps() {
            return Err(PyValueError::new_err(format!(
                "steps {k0}..{k1} outside 0..{}",
                self.schedule.steps()
            )));
        }
        let out = PyBuffer::<f64>::get(out)?;
        let width = self.wiring.width;
        if out.item_count() != (k1 - k0) * width || out.readonly() {
            return Err(PyValueError::new_err(format!(
                "out must be a writable buffer of {} x {width} float64",
                k1 - k0
            )));
        }
        Ok(out)
    }

    /// Fly steps `a..b` into the scratch chunk (sized for them) without the GIL.
    fn fly_chunk(
        &mut self,
        py: Python<'_>,
        c: &mut Instance,
        p: &mut Instance,
        a: usize,
        b: usize,
    ) -> Result<usize, Failure> {
        self.chunk.resize((b - a) * self.wiring.width, 0.0);
        let Flight {
            wiring,
            schedule,
            scratch,
            row,
            chunk,
        } = self;
        py.detach(|| closed_loop::fly(c, p, wiring, schedule, scratch, row, chunk, a, b))
    }
}

impl Drop for Flight {
    fn drop(&mut self) {
        let chunk = std::mem::take(&mut self.chunk);
        SPARE_CHUNK.with(|spare| {
            let mut spare = spare.borrow_mut();
            if chunk.capacity() > spare.capacity() {
                *spare = chunk;
            }
        });
    }
}

#[pymethods]
impl Flight {
    /// `ports`: (value references, row columns) of the controller's inputs, real outputs, Boolean
    /// outputs, the plant's inputs and outputs; `columns`: z, vz, z_meas, vz_meas, z_ref;
    /// `ts` (n + 1 points), `hs`, `z_ref`, `nz`, `nv` (n each): float64 buffers.
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        width: usize,
        ports: (PortArg, PortArg, PortArg, PortArg, PortArg),
        columns: (usize, usize, usize, usize, usize),
        ts: &Bound<'_, PyAny>,
        hs: &Bound<'_, PyAny>,
        z_ref: &Bound<'_, PyAny>,
        nz: &Bound<'_, PyAny>,
        nv: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (ci, co, cb, pi, po) = ports;
        let (z, vz, z_meas, vz_meas, z_ref_col) = columns;
        let wiring = Wiring {
            width,
            controller_inputs: port(ci),
            controller_real_outputs: port(co),
            controller_bool_outputs: port(cb),
            plant_inputs: port(pi),
            plant_outputs: port(po),
            z,
            vz,
            z_meas,
            vz_meas,
            z_ref: z_ref_col,
        };
        wiring.check().map_err(PyValueError::new_err)?;
        let schedule = Schedule {
            ts: floats(py, ts, "ts")?,
            hs: floats(py, hs, "hs")?,
            z_ref: floats(py, z_ref, "z_ref")?,
            nz: floats(py, nz, "nz")?,
            nv: floats(py, nv, "nv")?,
        };
        schedule.check().map_err(PyValueError::new_err)?;
        Ok(Flight {
            scratch: Scratch::new(&wiring),
            row: vec![0.0; width],
            chunk: SPARE_CHUNK.with(|spare| std::mem::take(&mut *spare.borrow_mut())),
            wiring,
            schedule,
        })
    }

    /// Steps of the flight.
    #[getter]
    fn steps(&self) -> usize {
        self.schedule.steps()
    }

    /// The row as the loop holds it now.
    fn row(&self) -> Vec<f64> {
        self.row.clone()
    }

    /// Replace the row (after the initialisation, which the Python side does call by call).
    fn set_row(&mut self, values: Vec<f64>) -> PyResult<()> {
        if values.len() != self.row.len() {
            return Err(PyValueError::new_err(format!(
                "the row has {} columns, not {}",
                self.row.len(),
                values.len()
            )));
        }
        self.row = values;
        Ok(())
    }

    /// Fly steps `k0..k1` and copy their rows into `out` (a writable float64 buffer of
    /// `(k1 - k0) x width` values); None, or `(k, "controller"|"plant", role, status)` of the
    /// failed call (`out` then holds the rows before `k`).
    fn fly(
        &mut self,
        py: Python<'_>,
        mut controller: PyRefMut<'_, Fmu>,
        mut plant: PyRefMut<'_, Fmu>,
        out: &Bound<'_, PyAny>,
        k0: usize,
        k1: usize,
    ) -> PyResult<Option<FailureTuple>> {
        let out = self.out_buffer(out, k0, k1)?;
        let result = self.fly_chunk(py, &mut controller.inst, &mut plant.inst, k0, k1);
        out.copy_from_slice(py, &self.chunk)?;
        Ok(result.err().map(failure_tuple))
    }

    /// [`fly`](Self::fly) of `k0..k1` in chunks ending at the multiples of `every`, stopping after
    /// the first chunk with a row that `watched` = (columns, z column, bound of |z|) flags
    /// (`closed_loop::Suspect`). Returns `(k, suspect, None)`: the rows before `k` are in
    /// `out`, and `suspect` says that the chunk ending at `k` holds a flagged row (else `k = k1`);
    /// or `(k, False, failure)` of the failed call at step `k`.
    #[allow(clippy::too_many_arguments)]
    fn fly_watched(
        &mut self,
        py: Python<'_>,
        mut controller: PyRefMut<'_, Fmu>,
        mut plant: PyRefMut<'_, Fmu>,
        out: &Bound<'_, PyAny>,
        k0: usize,
        k1: usize,
        every: usize,
        watched: (Vec<usize>, usize, f64),
    ) -> PyResult<(usize, bool, Option<FailureTuple>)> {
        self.out_buffer(out, k0, k1)?;
        let (cols, z, z_max) = watched;
        let suspect = Suspect { cols, z, z_max };
        suspect
            .check(self.wiring.width)
            .map_err(PyValueError::new_err)?;
        let (c, p) = (&mut controller.inst, &mut plant.inst);
        let width = self.wiring.width;
        // Chunk by chunk through the scratch chunk (its `every` rows stay in cache), each flown
        // without the GIL and copied into its rows of `out` (a view of them) with it.
        let (every, mut a) = (every.max(1), k0);
        while a < k1 {
            let b = k1.min((a / every + 1) * every);
            let result = self.fly_chunk(py, c, p, a, b);
            let rows = out.get_item(PySlice::new(py, (a - k0) as isize, (b - k0) as isize, 1))?;
            PyBuffer::<f64>::get(&rows)?.copy_from_slice(py, &self.chunk)?;
            if let Err(f) = result {
                return Ok((f.k, false, Some(failure_tuple(f))));
            }
            if suspect.any(&self.chunk, width) {
                return Ok((b, true, None));
            }
            a = b;
        }
        Ok((k1, false, None))
    }

    /// The benchmark's floor: `steps` steps of `h` from `t0` with the two FMUs connected directly
    /// (see `closed_loop::floor`); None, or the failure.
    fn floor(
        &mut self,
        py: Python<'_>,
        mut controller: PyRefMut<'_, Fmu>,
        mut plant: PyRefMut<'_, Fmu>,
        t0: f64,
        h: f64,
        steps: usize,
    ) -> Option<FailureTuple> {
        let (c, p) = (&mut controller.inst, &mut plant.inst);
        let Flight {
            wiring,
            scratch,
            row,
            ..
        } = self;
        py.detach(|| closed_loop::floor(c, p, wiring, scratch, row, t0, h, steps))
            .err()
            .map(failure_tuple)
    }
}

/// Write `header` then the CSV rows of `columns` (float64 buffers of one length; `ints[j]`: column
/// j written as `%d`) to `path`: the bytes of `hoverload.record_csv`'s Python writer
/// (`engine::csv`), formatted without the GIL.
#[pyfunction]
fn write_csv(
    py: Python<'_>,
    path: PathBuf,
    header: &str,
    columns: Vec<Bound<'_, PyAny>>,
    ints: Vec<bool>,
) -> PyResult<()> {
    let columns = columns
        .iter()
        .enumerate()
        .map(|(j, c)| floats(py, c, &format!("column {j}")))
        .collect::<PyResult<Vec<_>>>()?;
    let n = columns.first().map_or(0, Vec::len);
    if ints.len() != columns.len() || columns.iter().any(|c| c.len() != n) {
        return Err(PyValueError::new_err(format!(
            "write_csv: {} columns of lengths {:?} with {} integer flags: one length and one flag per column expected",
            columns.len(),
            columns.iter().map(Vec::len).collect::<Vec<_>>(),
            ints.len()
        )));
    }
    let text = py.detach(|| {
        let mut text = String::with_capacity(header.len() + 1 + n * columns.len() * 20);
        text.push_str(header);
        text.push('\n');
        engine::csv::rows(&columns, &ints, &mut text);
        text
    });
    std::fs::write(&path, text)
        .map_err(|e| PyOSError::new_err(format!("write_csv: {}: {e}", path.display())))
}

/// The native engine of Hoverload (see `hoverload.engine.native`).
#[pymodule]
fn hoverload_engine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Fmu>()?;
    m.add_class::<Flight>()?;
    m.add_function(wrap_pyfunction!(write_csv, m)?)?;
    m.add("ABI_VERSION", 1)?;
    Ok(())
}
