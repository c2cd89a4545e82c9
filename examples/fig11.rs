//! Figure 11 of the paper: writes `out/fig11.csv` and `out/fig11.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig11 [-- DURATION_S]`.

fn main() {
    mta::reproduce::example_main(mta::reproduce::Figure::Fig11);
}
