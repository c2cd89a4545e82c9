//! Figure 11 of the paper: writes `out/fig11.csv` and `out/fig11.png` and prints the table
//! quantity, paper, ours, difference. `cargo run --release --example fig11 [-- DURATION_S]`.

fn main() {
    let duration = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(mta::reproduce::DEFAULT_DURATION);
    let out = std::path::Path::new("out");
    match mta::reproduce::reproduce_figures(
        out,
        &[mta::reproduce::Figure::Fig11],
        duration,
        |_, table| println!("{table}"),
    ) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("fig11: {e}");
            std::process::exit(2);
        }
    }
}
