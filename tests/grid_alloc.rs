//! A GridMap that declares a huge grid but carries small layers is refused before anything
//! of the declared size is allocated (the node would otherwise allocate ~470 MB per such
//! message). Its own test binary: it counts the allocations of the whole process.

use irl_costmap::grid::{FeatureGrid, GridError, GridSpec};
use irl_costmap::msgs::std_msgs::Header;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, remembering the largest single allocation.
struct Largest;
static LARGEST: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Largest = Largest;

#[test]
fn a_declared_4096_squared_grid_with_small_layers_allocates_nothing_of_that_size() {
    let mut msg = FeatureGrid::empty(Header::default(), GridSpec { rows: 8, cols: 8, resolution: 0.25 }).to_grid_map();
    msg.info.length_x = 4096.0 * 0.25;
    msg.info.length_y = 4096.0 * 0.25;
    LARGEST.store(0, Ordering::Relaxed);
    let err = FeatureGrid::from_grid_map(&msg, &irl_costmap::grid::channel::ALL).unwrap_err();
    let largest = LARGEST.load(Ordering::Relaxed);
    assert!(matches!(err, GridError::LayerSize { .. }), "{err}");
    assert!(largest < 1 << 20, "decoding a 4096x4096 declaration allocated {largest} bytes at once");
}
