//! A fixed-seed slice of the mutation fuzzer (`examples/fuzz/`, whose doc
//! says how to run a long campaign): mutated fixtures and odd options
//! through the debug binary, every invariant of `engine::Class` checked.

#[path = "../../examples/fuzz/engine/mod.rs"]
mod engine;

use std::path::Path;
use std::time::Duration;

use engine::Class;

const SEED: u64 = 20261218;
const CASES: u64 = 200;

#[test]
fn fuzz_fixed_seed_keeps_every_invariant() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let fixtures = engine::fixtures(&root);
    let bin = Path::new(env!("CARGO_BIN_EXE_magfix"));
    let work = tempfile::tempdir().unwrap();
    // Two workers, each case in its own directory; tallied in case order.
    let results: Vec<(engine::Case, engine::Outcome)> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..2u64)
            .map(|w| {
                let (fixtures, work) = (&fixtures, work.path());
                sc.spawn(move || {
                    (w..CASES)
                        .step_by(2)
                        .map(|i| {
                            let case = engine::generate(SEED, i, fixtures);
                            let dir = work.join(format!("case{w}"));
                            // Debug-built runs of these small files take < 1 s;
                            // a hang costs 5 s.
                            let o = engine::run(bin, &case, &dir, Duration::from_secs(5));
                            (case, o)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(c, _)| c.index);
        all
    });
    let mut tally = engine::Tally::default();
    for (case, o) in &results {
        tally.add(case, o);
    }
    let report = tally.report(SEED);
    let violated: Vec<(Class, u64)> = results
        .iter()
        .flat_map(|(case, o)| o.failures.iter().map(|(c, _)| (*c, case.index)))
        .collect();
    eprintln!("{report}");
    assert!(
        violated.is_empty(),
        "invariants violated: {violated:?}\n{report}"
    );
    // The cases reach every kind of ending: successes, data errors or
    // refusals, and usage errors.
    for label in ["exit 0", "exit 1", "exit 2"] {
        assert!(
            tally.outcomes.get(label).copied().unwrap_or(0) >= 5,
            "fewer than 5 cases with {label}:\n{report}"
        );
    }
}
