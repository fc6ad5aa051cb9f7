//! The readers of untrusted files (SSD, parameter file, CSV record, damaged MCAP) on
//! mutations of their seed corpora (tests/fuzz/seeds): byte flips, cuts, insertions and
//! repeats, through the same harnesses as the cargo-fuzz targets (scripts/fuzz runs those
//! for longer). Each input must give a result or an error within the deadline, never a
//! panic, and pass its harness's properties.

#[path = "fuzz/harness/csv_reader.rs"]
mod csv_reader;
#[path = "fuzz/harness/params.rs"]
mod params;
#[path = "fuzz/harness/recover.rs"]
mod recover_harness;
#[path = "fuzz/harness/ssd.rs"]
mod ssd;

use proptest::prelude::*;
use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

/// One edit of an input, at a position given as a fraction of its length.
#[derive(Clone, Debug)]
enum Edit {
    Flip(f64, u8),
    Cut(f64, f64),
    Insert(f64, Vec<u8>),
    Repeat(f64, f64, u8),
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0, 1u8..=255).prop_map(|(p, x)| Edit::Flip(p, x)),
        (0.0..1.0, 0.0..0.2).prop_map(|(p, l)| Edit::Cut(p, l)),
        (0.0..1.0, prop::collection::vec(any::<u8>(), 1..16)).prop_map(|(p, b)| Edit::Insert(p, b)),
        (0.0..1.0, 0.0..0.05, 1u8..20).prop_map(|(p, l, n)| Edit::Repeat(p, l, n)),
        (0.0..1.0).prop_map(Edit::Truncate),
    ]
}

fn apply(mut data: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let at = |p: f64, len: usize| ((p * len as f64) as usize).min(len);
        let n = data.len();
        match e {
            Edit::Flip(p, x) if n > 0 => {
                let i = at(*p, n - 1);
                data[i] ^= x;
            }
            Edit::Cut(p, l) => {
                let i = at(*p, n);
                let j = (i + at(*l, n)).min(n);
                data.drain(i..j);
            }
            Edit::Insert(p, b) => {
                let i = at(*p, n);
                data.splice(i..i, b.iter().copied());
            }
            Edit::Repeat(p, l, k) => {
                let i = at(*p, n);
                let j = (i + at(*l, n)).min(n);
                let piece = data[i..j].to_vec();
                for _ in 0..*k {
                    data.splice(j..j, piece.iter().copied());
                }
            }
            Edit::Truncate(p) => data.truncate(at(*p, n)),
            _ => {}
        }
    }
    data
}

fn seeds(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz/seeds")
        .join(target);
    let mut out: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no seeds in {}", dir.display());
    out
}

/// Runs `harness` on `data` against a deadline.
fn within_deadline(harness: fn(&[u8]), data: Vec<u8>) -> Result<(), TestCaseError> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        harness(&data);
        let _ = tx.send(());
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(()) => Ok(()),
        Err(mpsc::RecvTimeoutError::Timeout) => Err(TestCaseError::fail("the reader hangs")),
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(TestCaseError::fail(
            "the reader panicked or broke its property",
        )),
    }
}

fn mutations(target: &'static str, harness: fn(&[u8]), cases: u32) {
    let corpus = seeds(target);
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    proptest!(config, |(pick in 0usize..64, edits in prop::collection::vec(edit(), 1..6))| {
        let data = apply(corpus[pick % corpus.len()].clone(), &edits);
        within_deadline(harness, data)?;
    });
}

#[test]
fn the_ssd_reader_survives_mutated_systems() {
    mutations("ssd", ssd::run, 3000);
}

#[test]
fn the_params_reader_survives_mutated_files() {
    mutations("params", params::run, 3000);
}

#[test]
fn the_csv_readers_survive_mutated_records() {
    mutations("csv_reader", csv_reader::run, 3000);
}

#[test]
fn recover_survives_mutated_logs() {
    mutations("recover", recover_harness::run, 1000);
}
