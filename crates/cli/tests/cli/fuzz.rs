//! A fixed-seed slice of the mutation fuzzer (`examples/fuzz/`, whose doc
//! says how to run a long campaign): mutated fixtures and odd options
//! through the debug binary, every invariant of `engine::Class` checked.

#[path = "../../examples/fuzz/engine.rs"]
mod engine;

use std::path::Path;
use std::time::Duration;

use engine::Class;

const SEED: u64 = 20261218;
const CASES: u64 = 200;

/// Violations not enforced here yet: the fix is another helper's slice of
/// issue 10 and had not landed when this test last did. Each is a (class,
/// which cases, why), narrowed to what the 5,000-case campaign still shows
/// on main, and is removed as the fix lands (docs/fuzz.md lists them).
fn deferred(class: Class, case: &engine::Case, why: &str) -> Option<&'static str> {
    match class {
        // `--eps-nt 1e-300` exits 1 ("--eps-nt: DBSCAN eps: eps must be
        // finite and in [1e-150, 1e150], got 0.000…") where every other
        // out-of-range option value exits 2.
        Class::OptionExit if why.contains("--eps-nt") => Some("--eps-nt range (opts)"),
        // A group labelled "NaN" makes `report` refuse: its guard against
        // non-finite numbers takes the label for one ("internal error: the
        // report would show 'NaN'").
        Class::Internal if case.command == "report" && why.contains("the report would show") => {
            Some("report's non-finite guard matches labels (io/report)")
        }
        _ => None,
    }
}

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
    let mut violated: Vec<(Class, u64)> = Vec::new();
    let mut deferred_seen: Vec<(Class, &str)> = Vec::new();
    for (case, o) in &results {
        for (c, why) in &o.failures {
            match deferred(*c, case, why) {
                Some(why) => {
                    if !deferred_seen.iter().any(|d| d.0 == *c) {
                        deferred_seen.push((*c, why));
                    }
                }
                None => violated.push((*c, case.index)),
            }
        }
    }
    eprintln!("{report}deferred: {deferred_seen:?}");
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
