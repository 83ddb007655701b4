//! No heap allocation inside the step loop: a counting global allocator watches
//! `Simulation::advance` after the start (which may allocate: tables, the cable, the field),
//! and the master's loop through the C API, fmi2DoStep and fmi2GetReal of every Real output.
//! One test in this binary, so no other test thread allocates meanwhile.

mod capi;

use dual_rotor_oct::fmi::exports::{fmi2DoStep, fmi2FreeInstance, fmi2GetReal};
use dual_rotor_oct::fmi::types::FMI2_TRUE;
use dual_rotor_oct::fmi::variables::{Causality, VarType};
use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    for (turbulence, control) in [(0.0, false), (0.1, true)] {
        let p = Parameters {
            turbulence_intensity: turbulence,
            depth_control: control,
            pump_rate: 0.023,
            ..Parameters::default()
        };
        let start = ALLOCATIONS.load(Ordering::Relaxed);
        let (mut sim, _) = Simulation::new(p, Inputs::default(), 0.0).unwrap();
        sim.advance(1.0).unwrap();
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        // The counter sees the start's allocations, so it would see the loop's.
        assert!(before > start + 10);
        for _ in 0..30 {
            sim.advance(1.0).unwrap();
            // What the FMU does after each step: compute the outputs.
            std::hint::black_box(sim.outputs());
        }
        let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(
            during, 0,
            "TI {turbulence}, control {control}: {during} allocations in 30 s of stepping"
        );
    }
    let inst = capi::instantiate("allocation");
    capi::start(inst);
    let outputs = capi::vrs_where(|ty, c| ty == VarType::Real && c == Causality::Output);
    let mut values = vec![0.0; outputs.len()];
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut t = 0.1;
    for _ in 0..30 {
        unsafe {
            capi::ok(fmi2DoStep(inst, t, 1.0, FMI2_TRUE));
            let n = outputs.len();
            capi::ok(fmi2GetReal(inst, outputs.as_ptr(), n, values.as_mut_ptr()));
        }
        t += 1.0;
    }
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 30 steps through the C API"
    );
    unsafe { fmi2FreeInstance(inst) };
}
