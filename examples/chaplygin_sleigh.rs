//! The Chaplygin sleigh (m = 1.5 kg, Izz = 0.2 kg m², a = 0.3 m) as CSV on standard output.
//!
//! `cargo run --release --example chaplygin_sleigh -- --q 0,0,0 --u 1,2 --t-end 10`
//! (`--q x,y,theta`, `--u u1,u3`; u2 = a u3 follows from the knife edge).
mod common;

fn main() {
    let system = mta::classic::chaplygin_sleigh(1.5, 0.2, 0.3).expect("valid model");
    common::main_for(system, "0,0,0", "1,2", 10.0);
}
