//! The cart-pole experiments' command line (see `cli.rs` for the commands). Native only:
//! `wasm-pack test` builds every target for wasm32, where the PNG/SVG renderer is absent.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    keep_freed_memory();
    cli::main()
}

/// Every training iteration allocates the same large batch arrays again. By default glibc hands
/// big freed blocks back to the OS and page-faults them in anew each time; keeping them made
/// the λ sweep about 5 % faster here, with byte-identical results.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    unsafe extern "C" {
        fn mallopt(param: i32, value: i32) -> i32;
    }
    const M_TRIM_THRESHOLD: i32 = -1;
    const M_TOP_PAD: i32 = -2;
    const M_MMAP_THRESHOLD: i32 = -3;
    // SAFETY: mallopt only changes allocator tuning; it is called before any other thread runs.
    unsafe {
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
        mallopt(M_TOP_PAD, 64 << 20);
    }
}

#[cfg(all(
    not(target_arch = "wasm32"),
    not(all(target_os = "linux", target_env = "gnu"))
))]
fn keep_freed_memory() {}

#[cfg(target_arch = "wasm32")]
fn main() {}
