//! Figure 12 of the paper: writes `out/fig12.csv` and `out/fig12.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig12 [-- DURATION_S]`.

fn main() {
    let duration = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(mta::reproduce::DEFAULT_DURATION);
    let out = std::path::Path::new("out");
    match mta::reproduce::reproduce_figures(
        out,
        &[mta::reproduce::Figure::Fig12],
        duration,
        |_, table| println!("{table}"),
    ) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("fig12: {e}");
            std::process::exit(2);
        }
    }
}
