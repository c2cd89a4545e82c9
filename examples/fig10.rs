//! Figure 10 of the paper: writes `out/fig10.csv` and `out/fig10.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig10 [-- DURATION_S]`.

fn main() {
    mta::reproduce::example_main(mta::reproduce::Figure::Fig10);
}
