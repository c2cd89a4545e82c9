//! Figure 09 of the paper: writes `out/fig09.csv` and `out/fig09.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig09 [-- DURATION_S]`.

fn main() {
    mta::reproduce::example_main(mta::reproduce::Figure::Fig09);
}
