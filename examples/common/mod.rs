//! Command line shared by the classical nonholonomic examples.

use std::io::Write;

use appell::integrate::Settings;
use appell::simulation::{Method, SimOptions};
use mta::classic::{Classic, parse_list};

/// Parses `--q`, `--u`, `--t-end`, `--rate`, `--rtol`, `--method` and writes the CSV to
/// standard output; exits with status 2 and one line on bad input.
pub fn main_for(system: Classic, default_q: &str, default_u: &str, default_t_end: f64) {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut q = default_q.to_string();
    let mut u = default_u.to_string();
    let (mut t_end, mut rate, mut rtol) = (default_t_end, 100.0, 1e-12);
    let mut method = Method::Dop853;
    let mut i = 0;
    let fail = |msg: String| -> ! {
        eprintln!("error: {msg}");
        std::process::exit(2)
    };
    let num = |flag: &str, s: Option<&String>| -> f64 {
        match s.map(|s| s.parse::<f64>()) {
            Some(Ok(x)) if x.is_finite() => x,
            _ => fail(format!("--{flag} needs a finite number")),
        }
    };
    while i < args.len() {
        let value = args.get(i + 1);
        match args[i].as_str() {
            "--q" => {
                q = value
                    .cloned()
                    .unwrap_or_else(|| fail("--q needs a value".into()))
            }
            "--u" => {
                u = value
                    .cloned()
                    .unwrap_or_else(|| fail("--u needs a value".into()))
            }
            "--t-end" => t_end = num("t-end", value),
            "--rate" => rate = num("rate", value),
            "--rtol" => rtol = num("rtol", value),
            "--method" => {
                method = value.and_then(|m| Method::from_name(m)).unwrap_or_else(|| {
                    fail("--method is one of dopri5, dop853, rk4, radau5".into())
                })
            }
            other => fail(format!(
                "unknown flag '{other}' (flags: --q --u --t-end --rate --rtol --method)"
            )),
        }
        i += 2;
    }
    if rate <= 0.0 || t_end < 0.0 {
        fail("--rate must be positive and --t-end non-negative".into());
    }
    let q = parse_list("q", &q).unwrap_or_else(|e| fail(e));
    let u = parse_list("u", &u).unwrap_or_else(|e| fail(e));
    let options = SimOptions {
        method,
        settings: Settings::default()
            .rtol(rtol)
            .atol(rtol)
            .max_steps(10_000_000),
        sample_rate: Some(rate),
        switch_partitions: true,
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    writeln!(out, "{}", system.header()).expect("stdout");
    let result = system.run(&q, &u, t_end, &options, |t, values| {
        let mut line = format!("{t}");
        for v in values {
            line.push(',');
            line.push_str(&format!("{v}"));
        }
        writeln!(out, "{line}").expect("stdout");
    });
    out.flush().expect("stdout");
    if let Err(e) = result {
        fail(e.to_string());
    }
}
