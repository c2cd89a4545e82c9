//! Figure 12 of the paper: writes `out/fig12.csv` and `out/fig12.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig12 [-- DURATION_S]`.

fn main() {
    mta::reproduce::example_main(mta::reproduce::Figure::Fig12);
}
