//! Every input the fuzzers (tests/fuzz, scripts/fuzz) ever crashed or hung on, and the
//! seed corpora, replayed through the same harnesses in the default test run.

#[path = "fuzz/harness/csv_reader.rs"]
mod csv_reader;
#[path = "fuzz/harness/fmi_calls.rs"]
mod fmi_calls;
#[path = "fuzz/harness/model_description.rs"]
mod model_description;
#[path = "fuzz/harness/recover.rs"]
mod recover_harness;

use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

/// Runs `harness` on every file of the target's regression and seed folders, each in a
/// thread with a deadline so that a hang fails the test instead of stalling it.
fn replay(target: &str, harness: fn(&[u8])) -> usize {
    let mut count = 0;
    for dir in ["regressions", "seeds"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz")
            .join(dir)
            .join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let path = entry.expect("readable folder").path();
            let data = std::fs::read(&path).expect("readable input");
            let (tx, rx) = mpsc::channel();
            std::thread::spawn(move || {
                harness(&data);
                let _ = tx.send(());
            });
            match rx.recv_timeout(Duration::from_secs(60)) {
                Ok(()) => count += 1,
                Err(mpsc::RecvTimeoutError::Timeout) => panic!("{} hangs", path.display()),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    panic!(
                        "{} fails its property (see the panic above)",
                        path.display()
                    )
                }
            }
        }
    }
    count
}

#[test]
fn fmi_call_sequences_that_once_failed_now_pass() {
    assert!(replay("fmi_calls", fmi_calls::run) >= 3);
}

#[test]
fn csv_inputs_replay() {
    assert!(replay("csv_reader", csv_reader::run) >= 2);
}

#[test]
fn model_descriptions_replay() {
    assert!(replay("model_description", model_description::run) >= 1);
}

#[test]
fn mcap_inputs_to_recover_replay() {
    assert!(replay("recover", recover_harness::run) >= 2);
}

#[path = "fuzz/harness/params.rs"]
mod params_harness;
#[path = "fuzz/harness/ssd.rs"]
mod ssd_harness;

#[test]
fn ssd_and_params_inputs_replay() {
    assert!(replay("ssd", ssd_harness::run) >= 1);
    assert!(replay("params", params_harness::run) >= 2);
}
