//! The `mta` command-line tool.
fn main() {
    println!("mta: under construction");
}
