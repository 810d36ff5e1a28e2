//! FK and Jacobian do not allocate: counted with a global allocator in this test binary.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use ambidex::kinematics::{load_urdf_file, SerialChain};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only this test's thread counts: the harness's own threads allocate when they like.
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fk_and_jacobian_do_not_allocate() {
    let m = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/config/robots/pa10.urdf")).unwrap();
    let c = SerialChain::new(&m, "base_link", "flange").unwrap();
    let mut ws = c.workspace();
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];
    let before = ALLOCS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let mut acc = 0.0;
    for _ in 0..100 {
        acc += c.fk_frame(&q).pos.x;
        acc += c.fk_jacobian(&q, &mut ws).pos.y;
        acc += c.joint_frame(&q, 3).pos.z;
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCS.load(Ordering::SeqCst);
    // The counter does count on this thread: one deliberate allocation shows up.
    COUNTING.with(|c| c.set(true));
    let probe = std::hint::black_box(vec![1u8; 16]);
    COUNTING.with(|c| c.set(false));
    assert_eq!(ALLOCS.load(Ordering::SeqCst) - after, 1, "the counter is blind");
    drop(probe);
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "FK/Jacobian allocated");
}
