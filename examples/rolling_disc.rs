//! The rolling disc (m = 2 kg, r = 0.5 m) as CSV on standard output.
//!
//! `cargo run --release --example rolling_disc -- --q 0,0,0,0.3,0 --u 0,6,-0.6407067142405417 --t-end 5`
//! (`--q x,y,psi,theta,phi`, `--u u1,u2,u3`: angular velocity along the lean frame's axes).
mod common;

fn main() {
    let system = mta::classic::rolling_disc(2.0, 0.5).expect("valid model");
    common::main_for(system, "0,0,0,0.3,0", "0,6,-0.6407067142405417", 5.0);
}
