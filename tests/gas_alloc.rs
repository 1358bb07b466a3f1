//! The time loop does not allocate: after the first step has filled the scratch pool, further
//! SSP-RK3 steps (1D and 2D, 1 and 2 threads) make no heap allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use shockbed::gas::*;

mod common;
mod gas_common;

use common::on_threads;

/// Counts allocations while `COUNTING` is set (all threads).
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in_steps<const D: usize>(cells: [usize; D], threads: usize) -> usize {
    on_threads(threads, || {
        let step_porosity = |x: [f64; D]| if x[0] < 0.5 { 1.0 } else { 0.6 };
        let mut s = gas_common::sod_box(cells, 0.3, Boundary::Reflective, step_porosity);
        gas_common::cfl_steps(&mut s, 3);
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        gas_common::cfl_steps(&mut s, 10);
        COUNTING.store(false, Ordering::Relaxed);
        ALLOCATIONS.load(Ordering::Relaxed)
    })
}

#[test]
fn steps_do_not_allocate() {
    // the counter sees allocations (so a zero below means something)
    COUNTING.store(true, Ordering::Relaxed);
    let probe = std::hint::black_box(vec![1.0f64; 16]);
    COUNTING.store(false, Ordering::Relaxed);
    assert!(ALLOCATIONS.load(Ordering::Relaxed) >= 1 && probe.len() == 16);
    assert_eq!(allocations_in_steps([20_000], 1), 0, "1D, 1 thread");
    assert_eq!(allocations_in_steps([20_000], 2), 0, "1D, 2 threads");
    assert_eq!(allocations_in_steps([200, 150], 1), 0, "2D, 1 thread");
    assert_eq!(allocations_in_steps([200, 150], 2), 0, "2D, 2 threads");
}
