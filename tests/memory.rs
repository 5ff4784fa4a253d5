//! The engine's memory estimate against what it really allocates: a
//! counting allocator records the peak of live heap bytes while a 3D
//! workspace is computed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use hyrecro::workspace::Axis;
use hyrecro::workspace::memory_estimate;
use hyrecro::{Method, Robot, Scene, compute};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The peak of live heap bytes above the level at the start, while `f` runs.
fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed) - base)
}

#[test]
fn the_estimate_bounds_the_engines_peak_and_is_not_far_above_it() {
    let robot = Robot::default();
    let mut scene = Scene::example(1).unwrap();
    for (k, n) in [(0, 100), (1, 100)] {
        scene.slice.grid.axes[k].n = n;
    }
    scene.slice.grid.axes[2] = Axis {
        min: -40.0,
        max: 40.0,
        n: 100,
    };
    let alone = scene.slice.without_structure();
    for (method, slice) in [
        (Method::Fast, &alone),
        (Method::MonteCarlo, &alone),
        (Method::Fast, &scene.slice),
    ] {
        let options = {
            let mut o = scene.options();
            o.method = method;
            o.samples = 20;
            o
        };
        // Warm up rayon's pool, so its threads are not counted.
        let warm_up = {
            let mut o = options.clone();
            o.samples = 1;
            o
        };
        let _ = compute(&robot, slice, &warm_up);
        let (ws, peak) = peak_during(|| compute(&robot, slice, &options).unwrap());
        let structure = !ws.structure.is_empty();
        assert_eq!(structure, slice.has_structure());
        let estimate = memory_estimate(&ws.slice.grid, ws.branches.len(), structure) as usize;
        eprintln!("{method:?}, structure {structure}: peak {peak} B, estimate {estimate} B");
        assert!(
            peak <= estimate,
            "{method:?}: peak {} MiB above the estimate {} MiB",
            peak >> 20,
            estimate >> 20
        );
        assert!(
            estimate <= peak * 2,
            "{method:?}: the estimate {} MiB is more than twice the peak {} MiB",
            estimate >> 20,
            peak >> 20
        );
        assert!(ws.branches.iter().all(|b| b.reachable.count() > 0));
    }
}
