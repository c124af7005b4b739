//! The Gauss-Seidel communication steps of `python/src/hoverload/master.py` (`_loop`), on two
//! [`Instance`]s and one row laid out as the record.
//!
//! Per step `k` over `[ts[k], ts[k] + hs[k]]`, in the order and with the floating-point operations
//! of the fmpy engine:
//!
//! 1. `row[z_meas] = row[z] + nz[k]`, `row[vz_meas] = row[vz] + nv[k]`, `row[z_ref] = z_ref[k]`;
//! 2. controller: set its real inputs from the row, `DoStep(ts[k], hs[k])`, get its real outputs
//!    and then its Boolean ones (as 0.0 / 1.0) into the row;
//! 3. the row is copied into the record (row `k`);
//! 4. plant: set its inputs from the row, `DoStep(ts[k], hs[k])`, get its outputs into the row.
//!
//! Which row columns each variable reads or writes ([`Wiring`]) comes from the Python side (the
//! record's column list and the components' variable names), so the loop knows no variable
//! names: an FMU with more outputs, flown by a master with more record columns, is flown alike.
//! A status above Warning ends the chunk with a [`Failure`] naming the step, the FMU and the call.
//!
//! [`Suspect`] is the native side of the master's divergence watch: the watch (Python) may end a
//! run only after a chunk holding a row with a non-finite value in its columns or |z| above its
//! bound, so the extension's `Flight.fly_watched` flies chunk after chunk and hands back only
//! such a chunk, for the watch to look at; the watch is not called for the others (the same
//! stop, fewer calls).

use crate::abi::Instance;

/// The columns and value references of the connections (one entry per variable).
#[derive(Debug, Clone, Default)]
pub struct Wiring {
    /// Columns of the row (= of the record).
    pub width: usize,
    pub controller_inputs: Port,
    pub controller_real_outputs: Port,
    pub controller_bool_outputs: Port,
    pub plant_inputs: Port,
    pub plant_outputs: Port,
    /// The plant's altitude and velocity columns, the controller's measured altitude and velocity
    /// columns (plant value plus noise) and the reference column.
    pub z: usize,
    pub vz: usize,
    pub z_meas: usize,
    pub vz_meas: usize,
    pub z_ref: usize,
}

/// Variables of one FMU connected to row columns: `vrs[i]` is read from / written to `cols[i]`.
#[derive(Debug, Clone, Default)]
pub struct Port {
    pub vrs: Vec<u32>,
    pub cols: Vec<usize>,
}

impl Port {
    fn check(&self, width: usize, what: &str) -> Result<(), String> {
        if self.vrs.len() != self.cols.len() {
            return Err(format!(
                "{what}: {} value references for {} columns",
                self.vrs.len(),
                self.cols.len()
            ));
        }
        match self.cols.iter().find(|&&c| c >= width) {
            Some(c) => Err(format!("{what}: column {c} outside the row of {width}")),
            None => Ok(()),
        }
    }
}

impl Wiring {
    /// Every column inside the row, as many columns as value references.
    pub fn check(&self) -> Result<(), String> {
        self.controller_inputs
            .check(self.width, "controller inputs")?;
        self.controller_real_outputs
            .check(self.width, "controller real outputs")?;
        self.controller_bool_outputs
            .check(self.width, "controller Boolean outputs")?;
        self.plant_inputs.check(self.width, "plant inputs")?;
        self.plant_outputs.check(self.width, "plant outputs")?;
        match [self.z, self.vz, self.z_meas, self.vz_meas, self.z_ref]
            .into_iter()
            .find(|&c| c >= self.width)
        {
            Some(c) => Err(format!("column {c} outside the row of {}", self.width)),
            None => Ok(()),
        }
    }
}

/// The per-step inputs of a flight: communication points, steps, reference and noise.
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    pub ts: Vec<f64>,
    pub hs: Vec<f64>,
    pub z_ref: Vec<f64>,
    pub nz: Vec<f64>,
    pub nv: Vec<f64>,
}

impl Schedule {
    /// Steps of the flight.
    pub fn steps(&self) -> usize {
        self.hs.len()
    }

    /// The arrays agree: `ts` one longer than the others.
    pub fn check(&self) -> Result<(), String> {
        let n = self.hs.len();
        if self.ts.len() != n + 1
            || self.z_ref.len() != n
            || self.nz.len() != n
            || self.nv.len() != n
        {
            return Err(format!(
                "schedule: {} points, {} steps, {} references, {}/{} noise samples",
                self.ts.len(),
                n,
                self.z_ref.len(),
                self.nz.len(),
                self.nv.len()
            ));
        }
        Ok(())
    }
}

/// Which FMU failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Who {
    Controller,
    Plant,
}

/// The call that failed, by role (the FMI function name depends on the version).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetReal,
    DoStep,
    GetReal,
    GetBoolean,
}

/// A step whose call returned Discard, Error or Fatal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Failure {
    /// The step (`ts[k]`).
    pub k: usize,
    pub who: Who,
    pub call: Call,
    pub status: i32,
}

/// Scratch values of the ports (no allocation per step).
#[derive(Debug, Default)]
pub struct Scratch {
    ci: Vec<f64>,
    co: Vec<f64>,
    cb: Vec<f64>,
    pi: Vec<f64>,
    po: Vec<f64>,
}

impl Scratch {
    pub fn new(w: &Wiring) -> Scratch {
        Scratch {
            ci: vec![0.0; w.controller_inputs.vrs.len()],
            co: vec![0.0; w.controller_real_outputs.vrs.len()],
            cb: vec![0.0; w.controller_bool_outputs.vrs.len()],
            pi: vec![0.0; w.plant_inputs.vrs.len()],
            po: vec![0.0; w.plant_outputs.vrs.len()],
        }
    }
}

#[inline]
fn gather(row: &[f64], cols: &[usize], into: &mut [f64]) {
    for (v, &c) in into.iter_mut().zip(cols) {
        *v = row[c];
    }
}

#[inline]
fn scatter(from: &[f64], cols: &[usize], row: &mut [f64]) {
    for (&v, &c) in from.iter().zip(cols) {
        row[c] = v;
    }
}

/// A status above Warning as the failed call.
#[inline]
fn check(status: i32, call: Call) -> Result<(), (Call, i32)> {
    if status > 1 {
        Err((call, status))
    } else {
        Ok(())
    }
}

/// The controller's step: its inputs from `scratch.ci`, `DoStep(tc, h)`, its real outputs into
/// `scratch.co`, then its Boolean ones into `scratch.cb`.
#[inline]
fn tick_controller(
    c: &mut Instance,
    w: &Wiring,
    scratch: &mut Scratch,
    tc: f64,
    h: f64,
) -> Result<(), (Call, i32)> {
    check(
        c.set_real(&w.controller_inputs.vrs, &scratch.ci),
        Call::SetReal,
    )?;
    check(c.do_step(tc, h), Call::DoStep)?;
    check(
        c.get_real(&w.controller_real_outputs.vrs, &mut scratch.co),
        Call::GetReal,
    )?;
    if !w.controller_bool_outputs.vrs.is_empty() {
        check(
            c.get_boolean(&w.controller_bool_outputs.vrs, &mut scratch.cb),
            Call::GetBoolean,
        )?;
    }
    Ok(())
}

/// The plant's step: its inputs from `scratch.pi`, `DoStep(tc, h)`, its outputs into `scratch.po`.
#[inline]
fn tick_plant(
    p: &mut Instance,
    w: &Wiring,
    scratch: &mut Scratch,
    tc: f64,
    h: f64,
) -> Result<(), (Call, i32)> {
    check(p.set_real(&w.plant_inputs.vrs, &scratch.pi), Call::SetReal)?;
    check(p.do_step(tc, h), Call::DoStep)?;
    check(
        p.get_real(&w.plant_outputs.vrs, &mut scratch.po),
        Call::GetReal,
    )
}

fn failure(k: usize, who: Who) -> impl Fn((Call, i32)) -> Failure {
    move |(call, status)| Failure {
        k,
        who,
        call,
        status,
    }
}

/// Fly steps `k0..k1` (see the module comment); `record` receives rows `k0..k1` (its row `i` is
/// step `k0 + i`, `width` values each). Returns the steps completed (`k1 - k0`), or the failure.
/// On a failure at step `k` the record holds the rows before `k` (and row `k` if the plant failed).
#[allow(clippy::too_many_arguments)]
pub fn fly(
    controller: &mut Instance,
    plant: &mut Instance,
    w: &Wiring,
    s: &Schedule,
    scratch: &mut Scratch,
    row: &mut [f64],
    record: &mut [f64],
    k0: usize,
    k1: usize,
) -> Result<usize, Failure> {
    for (k, out) in (k0..k1).zip(record.chunks_exact_mut(w.width)) {
        row[w.z_meas] = row[w.z] + s.nz[k];
        row[w.vz_meas] = row[w.vz] + s.nv[k];
        row[w.z_ref] = s.z_ref[k];
        let (tc, h) = (s.ts[k], s.hs[k]);
        gather(row, &w.controller_inputs.cols, &mut scratch.ci);
        tick_controller(controller, w, scratch, tc, h).map_err(failure(k, Who::Controller))?;
        scatter(&scratch.co, &w.controller_real_outputs.cols, row);
        scatter(&scratch.cb, &w.controller_bool_outputs.cols, row);
        out.copy_from_slice(row);
        gather(row, &w.plant_inputs.cols, &mut scratch.pi);
        tick_plant(plant, w, scratch, tc, h).map_err(failure(k, Who::Plant))?;
        scatter(&scratch.po, &w.plant_outputs.cols, row);
    }
    Ok(k1 - k0)
}

/// What the divergence watch can stop a run for (see the module comment): a non-finite value in
/// one of `cols`, or |row\[z\]| > `z_max` (a NaN z counts, as it is non-finite).
#[derive(Debug, Clone, Default)]
pub struct Suspect {
    pub cols: Vec<usize>,
    pub z: usize,
    pub z_max: f64,
}

impl Suspect {
    /// Every column inside a row of `width`.
    pub fn check(&self, width: usize) -> Result<(), String> {
        match self.cols.iter().chain([&self.z]).find(|&&c| c >= width) {
            Some(c) => Err(format!("watched column {c} outside the row of {width}")),
            None if self.z_max.is_nan() => Err("the watched bound of |z| is NaN".into()),
            None => Ok(()),
        }
    }

    /// Whether a row of `rows` (rows of `width` values) is one the watch may stop the run for.
    pub fn any(&self, rows: &[f64], width: usize) -> bool {
        rows.chunks_exact(width).any(|r| {
            let z = r[self.z].abs();
            z.is_nan() || z > self.z_max || self.cols.iter().any(|&c| !r[c].is_finite())
        })
    }
}

/// The floor of the benchmark: the same FMU calls as [`fly`] for `steps` steps of `h` from
/// `t0`, the two FMUs connected directly (no row, no record, no noise, the controller's other
/// inputs as the row holds them). What the master adds to this is its own cost.
#[allow(clippy::too_many_arguments)]
pub fn floor(
    controller: &mut Instance,
    plant: &mut Instance,
    w: &Wiring,
    scratch: &mut Scratch,
    row: &[f64],
    t0: f64,
    h: f64,
    steps: usize,
) -> Result<(), Failure> {
    let (ci, co, pi, po) = (
        &w.controller_inputs,
        &w.controller_real_outputs,
        &w.plant_inputs,
        &w.plant_outputs,
    );
    // Where the plant's z and vz go among the controller's inputs, and where the plant's input
    // (its thrust) comes from among the controller's outputs.
    let at = |cols: &[usize], col: usize| cols.iter().position(|&c| c == col);
    let feed: Vec<(usize, usize)> = [(w.z_meas, w.z), (w.vz_meas, w.vz)]
        .into_iter()
        .filter_map(|(to, from)| Some((at(&ci.cols, to)?, at(&po.cols, from)?)))
        .collect();
    let drive: Vec<(usize, usize)> = pi
        .cols
        .iter()
        .enumerate()
        .filter_map(|(i, &c)| Some((i, at(&co.cols, c)?)))
        .collect();
    gather(row, &ci.cols, &mut scratch.ci);
    gather(row, &po.cols, &mut scratch.po);
    gather(row, &pi.cols, &mut scratch.pi);
    for k in 0..steps {
        let tc = t0 + k as f64 * h;
        for &(to, from) in &feed {
            scratch.ci[to] = scratch.po[from];
        }
        tick_controller(controller, w, scratch, tc, h).map_err(failure(k, Who::Controller))?;
        for &(to, from) in &drive {
            scratch.pi[to] = scratch.co[from];
        }
        tick_plant(plant, w, scratch, tc, h).map_err(failure(k, Who::Plant))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn port(vrs: &[u32], cols: &[usize]) -> Port {
        Port {
            vrs: vrs.to_vec(),
            cols: cols.to_vec(),
        }
    }

    #[test]
    fn a_column_outside_the_row_is_refused() {
        let mut w = Wiring {
            width: 4,
            plant_outputs: port(&[1, 2], &[0, 3]),
            ..Wiring::default()
        };
        assert!(w.check().is_ok());
        w.plant_outputs = port(&[1, 2], &[0, 4]);
        assert!(w.check().unwrap_err().contains("column 4"));
        w.plant_outputs = port(&[1], &[0, 1]);
        assert!(
            w.check()
                .unwrap_err()
                .contains("1 value references for 2 columns")
        );
    }

    #[test]
    fn the_suspect_rows_are_those_the_watch_could_stop_for() {
        let s = Suspect {
            cols: vec![0, 2],
            z: 2,
            z_max: 100.0,
        };
        let width = 3;
        assert!(!s.any(&[0.0, f64::NAN, 5.0, 1.0, 2.0, -100.0], width)); // column 1 is not watched
        assert!(s.any(&[0.0, 0.0, 100.5], width));
        assert!(s.any(&[0.0, 0.0, -100.5], width));
        assert!(s.any(&[f64::INFINITY, 0.0, 0.0], width));
        assert!(s.any(&[0.0, 0.0, f64::NAN], width));
        assert!(!s.any(&[], width));
        assert!(s.check(3).is_ok());
        assert!(s.check(2).unwrap_err().contains("column 2"));
    }

    #[test]
    fn a_schedule_needs_one_more_point_than_steps() {
        let mut s = Schedule {
            ts: vec![0.0, 1.0],
            hs: vec![1.0],
            z_ref: vec![5.0],
            nz: vec![0.0],
            nv: vec![0.0],
        };
        assert!(s.check().is_ok());
        s.ts.pop();
        assert!(s.check().is_err());
    }
}
