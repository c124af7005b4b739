//! L14 of issue 17 on a Cortex-M4F: qemu's ARM MPS2 with the AN386 FPGA image (or, with the
//! feature `m7`, the Cortex-M7 of the AN500). Flies the closed loop with hoverload-law and prints
//! over semihosting the board's FPU state, the stack the flight needed (painted and measured), the
//! law's RAM and, as the first word of its last line, L14's hash; then ends qemu (exit status 0,
//! or 1 after a panic).

#![no_std]
#![no_main]

mod l14;
mod stack;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use hoverload_law::{Inputs, Params, State};

/// The board this image is built for (firmware/memory-m4f.x, memory-m7.x).
#[cfg(not(feature = "m7"))]
const BOARD: &str = "MPS2 AN386 (Cortex-M4F, single-precision FPU: f64 in soft-float)";
#[cfg(feature = "m7")]
const BOARD: &str = "MPS2 AN500 (Cortex-M7, double-precision FPU)";

/// CPACR's CP10 and CP11 fields (bits 20-23): full access to the FPU.
const CPACR_FPU_FULL: u32 = 0xF << 20;

#[entry]
fn main() -> ! {
    let core = cortex_m::Peripherals::take().expect("first take");
    let cpacr = core.SCB.cpacr.read();
    assert_eq!(cpacr & CPACR_FPU_FULL, CPACR_FPU_FULL, "FPU not enabled");
    hprintln!(
        "hoverload firmware on the {}, FPU enabled (CPACR {:#010x})",
        BOARD,
        cpacr
    );

    let base = stack::pointer();
    let painted = stack::paint();
    let (flight, step_sp) = fly();
    let lowest = painted.lowest_touched();
    hprintln!(
        "stack: the law's step {} bytes (from its call), the L14 run {} bytes below main's frame, \
         {} bytes from the top of RAM; {} bytes never touched",
        step_sp - lowest,
        base - lowest,
        stack::top() - lowest,
        painted.untouched()
    );
    hprintln!(
        "law RAM: State {} bytes, Params {} bytes, Inputs {} bytes",
        size_of::<State>(),
        size_of::<Params>(),
        size_of::<Inputs>()
    );
    hprintln!(
        "z {} v {} after {} samples",
        flight.z,
        flight.v,
        l14::SAMPLES
    );
    hprintln!("{:016x} L14", flight.hash);
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

/// L14 with the law: parameters thrust_max = 56 N and m_hat_start = 2 kg, the rest default
/// (checked as the FMU checks them); the law initialized on the first measurement (the FMU's
/// ExitInitializationMode), then one sample per step with z_ref = 5 m, the other inputs 0.
/// Also returns the stack pointer at the call of the law's step.
#[inline(never)]
fn fly() -> (l14::Flight, usize) {
    let params = Params {
        thrust_max: 56.0,
        m_hat_start: 2.0,
        ..Params::DEFAULT
    };
    if let Err(refusal) = hoverload_law::params::check(&params) {
        panic!("L14's parameters refused: {refusal}");
    }
    let mut state = None;
    let mut step_sp = 0;
    let flight = l14::fly(|_k, z, vz| {
        let inputs = Inputs {
            z,
            vz,
            z_ref: l14::Z_REF,
            ..Inputs::default()
        };
        let state = state.get_or_insert_with(|| law_calls::initialize(&params, &inputs));
        step_sp = stack::pointer();
        let out = law_calls::step(state, &params, &inputs, l14::H);
        [out.thrust, out.m_hat, out.d_hat]
    });
    (flight, step_sp)
}

/// The calls into the law, kept out of line so that the law's code, inlined into them, is
/// counted as the law's in the footprint (fmu-build/src/firmware.rs attributes this module's
/// symbols to it).
mod law_calls {
    use hoverload_law::controller::{self, Outputs, State};
    use hoverload_law::{Inputs, Params};

    /// The state at initialization on the first inputs.
    #[inline(never)]
    pub fn initialize(params: &Params, inputs: &Inputs) -> State {
        controller::initialize(params, inputs).0
    }

    /// One sample over a step of `h` seconds: the outputs to hold.
    #[inline(never)]
    pub fn step(state: &mut State, params: &Params, inputs: &Inputs, h: f64) -> Outputs {
        controller::step(state, params, inputs, h).1
    }
}

/// A panic prints its message over semihosting and ends qemu with a failure status.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    halt()
}

/// Where a run ends if no debugger took the exit: asleep, for good.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
