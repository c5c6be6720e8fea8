//! The cart-pole experiments' command line (see `cli.rs` for the commands). Native only:
//! `wasm-pack test` builds every target for wasm32, where the PNG/SVG renderer is absent.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
