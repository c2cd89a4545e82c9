//! The articulated cart (rear 2 kg / 0.1 kg m², front 1 kg / 0.05 kg m², l_r = 0.25 m,
//! l_f = 0.35 m) as CSV on standard output.
//!
//! `cargo run --release --example articulated_cart -- --q 0,0,0,0.3 --u 1,0.5 --t-end 10`
//! (`--q x,y,theta,beta`, `--u u1,u4`; u2, u3 follow from the two knife edges).
mod common;

fn main() {
    let system =
        mta::classic::articulated_cart(2.0, 0.1, 1.0, 0.05, 0.25, 0.35).expect("valid model");
    common::main_for(system, "0,0,0,0.3", "1,0.5", 10.0);
}
