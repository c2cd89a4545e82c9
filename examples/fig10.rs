//! Figure 10 of the paper: writes `out/fig10.csv` and `out/fig10.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig10 [-- DURATION_S]`.

fn main() {
    let duration = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(mta::reproduce::DEFAULT_DURATION);
    let out = std::path::Path::new("out");
    match mta::reproduce::reproduce_figures(
        out,
        &[mta::reproduce::Figure::Fig10],
        duration,
        |_, table| println!("{table}"),
    ) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("fig10: {e}");
            std::process::exit(2);
        }
    }
}
