//! What a test host may read of an instance the exported functions made,
//! without knowing its type: the state machine's state and how many FMU
//! states it holds for the host, and the interface it was made for. The dev host (`crates/fmi2-host`) and the
//! random-call tests compare these with what they predict; nothing else
//! of an instance is reachable from outside the crate.

use crate::Interface;
use crate::engine::boundary::Component;
use crate::engine::state::InstanceState;
use std::ffi::c_void;

/// An instance as a test sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InstanceView {
    /// The state machine's state (FMI 2.0's names; [`InstanceState::name`]).
    pub state: InstanceState,
    /// FMU states handed to the host and not yet freed.
    pub live_fmu_states: usize,
    /// Co-simulation or Model Exchange.
    pub interface: Interface,
}

/// The instance behind `instance` (of either standard), or `None` for NULL
/// or a pointer that is not a live instance of this exporter.
///
/// # Safety
/// `instance` must be NULL or point to readable memory of at least an
/// instance's size (a host passes back what an instantiation returned), and
/// no call may use the instance meanwhile.
pub unsafe fn inspect(instance: *mut c_void) -> Option<InstanceView> {
    // SAFETY: the caller's contract is `Component::new`'s.
    let instance = unsafe { Component::new(instance) }.instance()?;
    Some(InstanceView {
        state: instance.state,
        live_fmu_states: instance.live_fmu_states(),
        interface: instance.interface,
    })
}
