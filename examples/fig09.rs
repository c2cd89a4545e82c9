//! Figure 09 of the paper: writes `out/fig09.csv` and `out/fig09.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig09 [-- DURATION_S]`.

fn main() {
    let duration = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(mta::reproduce::DEFAULT_DURATION);
    let out = std::path::Path::new("out");
    match mta::reproduce::reproduce_figures(
        out,
        &[mta::reproduce::Figure::Fig09],
        duration,
        |_, table| println!("{table}"),
    ) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("fig09: {e}");
            std::process::exit(2);
        }
    }
}
