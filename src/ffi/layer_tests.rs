//! The call guard through a whole FMI entry path (FMI 3.0, whose logger is not variadic): what
//! the importer sees when the guard's process-wide barrier fails (issue 20 point 1) and when a
//! callback calls back into its own instance (point 2).

use crate::core::Model;
use crate::ffi::guard::tests::{Barrier, set_barrier};
use crate::fmi3::abi::{self, fmi3Instance, fmi3InstanceEnvironment, fmi3Status, fmi3String};
use crate::models::probe::Probe;
use std::ffi::{CStr, CString, c_void};
use std::sync::Mutex;

type Log = Mutex<Vec<(fmi3Status, String)>>;

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: `env` is the `Log` the test passed; `message` a C string.
    let (log, text) = unsafe { (&*(env as *const Log), CStr::from_ptr(message)) };
    log.lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

fn instantiate(log: &Log) -> fmi3Instance {
    let name = CString::new("guarded").unwrap();
    let token = CString::new(Probe::INFO.guid).unwrap();
    // SAFETY: valid strings, no required variables, `log` outlives the instance.
    let c = unsafe {
        abi::instantiate_co_simulation::<Probe>(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            log as *const Log as *mut c_void,
            Some(record),
            None,
        )
    };
    assert!(!c.is_null());
    c
}

fn enter_init(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is live.
    unsafe { abi::enter_initialization_mode::<Probe>(c, 0, 0.0, 0.0, 0, 0.0) }
}

/// The addresses of instances are plain numbers to another thread.
struct Ptr(fmi3Instance);
// SAFETY: the instance is used by one thread at a time in these tests.
unsafe impl Send for Ptr {}

/// Point 1: a barrier failure after registration is logged as such (a warning naming the
/// function and membarrier, not "another call is still running"); the call goes on, and the
/// instance stays usable and freeable from that thread.
#[test]
fn a_failed_barrier_is_logged_and_the_instance_stays_usable_and_freeable() {
    if !super::super::guard::tests::biased() {
        return; // no bias on this system: nothing to revoke
    }
    let log = Log::default();
    let c = Ptr(instantiate(&log));
    let c = std::thread::scope(|s| {
        s.spawn(|| {
            let c = c;
            set_barrier(Barrier::Fail);
            assert_eq!(enter_init(c.0), 0, "{:?}", log.lock().unwrap());
            // SAFETY: `c` is live.
            assert_eq!(unsafe { abi::exit_initialization_mode::<Probe>(c.0) }, 0);
            c
        })
        .join()
        .unwrap()
    });
    let msgs = std::mem::take(&mut *log.lock().unwrap());
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    let (status, text) = &msgs[0];
    assert_eq!(*status, 1, "a warning: {text}");
    assert!(
        text.contains("fmi3EnterInitializationMode")
            && text.contains("membarrier")
            && !text.contains("still running"),
        "{text}"
    );
    // Freed from the creating thread (now on the shared path): nothing logged.
    // SAFETY: `c` is live and not used again.
    unsafe { abi::free_instance::<Probe>(c.0) };
    assert!(log.lock().unwrap().is_empty(), "{:?}", log.lock().unwrap());
}
