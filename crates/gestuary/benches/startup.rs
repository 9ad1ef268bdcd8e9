//! What the built-in lexicon costs at startup: reading its MURML text
//! (XML parse, every template with the positions of its nodes) into the
//! lexicon, as every `gestus realize` does once. Prints a table.
//!
//! `cargo bench -p gestus-gestuary --bench startup`

use std::hint::black_box;
use std::time::Instant;

use gestus_gestuary::lexicon::{DEFAULT_LEXICON_NAME, DEFAULT_LEXICON_XML};
use gestus_gestuary::{read_str, Lexicon};

fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn main() {
    let runs = 51;
    let parse_only = median_ms(runs, || {
        black_box(roxmltree::Document::parse_with_options(
            black_box(DEFAULT_LEXICON_XML),
            roxmltree::ParsingOptions {
                allow_dtd: true,
                ..Default::default()
            },
        ))
        .map(|_| ())
        .ok();
    });
    let read = median_ms(runs, || {
        let parsed = read_str(DEFAULT_LEXICON_NAME, black_box(DEFAULT_LEXICON_XML)).expect("reads");
        black_box(Lexicon::from_document(&parsed.value));
    });
    // The same text on one line (as a generator may write it): positions
    // on a long line cost what they cost on short ones.
    let one_line = DEFAULT_LEXICON_XML.replace('\n', " ");
    let read_one_line = median_ms(runs, || {
        let parsed = read_str(DEFAULT_LEXICON_NAME, black_box(&one_line)).expect("reads");
        black_box(Lexicon::from_document(&parsed.value));
    });
    let templates = read_str(DEFAULT_LEXICON_NAME, DEFAULT_LEXICON_XML)
        .map(|p| Lexicon::from_document(&p.value).entries.len())
        .unwrap_or(0);
    println!(
        "built-in lexicon: {} kB, {templates} templates; median of {runs} runs",
        DEFAULT_LEXICON_XML.len() / 1000
    );
    println!("| step | time | target |");
    println!("|---|---:|---:|");
    println!("| XML parse alone (roxmltree) | {parse_only:.3} ms | - |");
    println!("| read into the lexicon (parse, templates, positions) | {read:.3} ms | < 2 ms |");
    println!("| the same text on one line | {read_one_line:.3} ms | as above |");
}
