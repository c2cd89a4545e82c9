//! Figure 13 of the paper: writes `out/fig13.csv` and `out/fig13.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig13 [-- DURATION_S]`.

fn main() {
    mta::reproduce::example_main(mta::reproduce::Figure::Fig13);
}
