//! The options a warning names (`magfix::OptionName`): each has the
//! command line's spelling, a flag of `magfix correct`, and the Python
//! binding's, a keyword argument named as the option's field; warnings are
//! rendered from the option, never by rewriting their text.

use crate::util::run_ok;
use magfix::{OptionName, Warning};
use magfix_cli::opts::Words;

#[test]
fn every_option_a_warning_names_has_both_spellings() {
    let help = run_ok(&["correct", "--help"], None).stdout_str();
    let flags: Vec<&str> = help
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("--"))
        .map(|l| l.split([' ', ',']).next().unwrap_or(""))
        .collect();
    for o in OptionName::ALL {
        let cli = Words::Cli.option(o);
        let py = Words::Python.option(o);
        assert!(
            flags.contains(&cli.trim_start_matches("--")),
            "{o:?}: {cli} is not a flag of magfix correct"
        );
        // The binding's keyword arguments are the options' field names
        // (python/tests/test_warnings.py checks them against its signature).
        assert_eq!(py, o.field());
        assert!(
            py.chars().all(|c| c.is_ascii_lowercase() || c == '_'),
            "{py}"
        );
        assert_eq!(Words::Cli.suggestion(o), cli);
        assert_eq!(Words::Python.suggestion(o), format!("{py}=True"));
    }
}

#[test]
fn a_warning_is_rendered_from_its_options() {
    let suggested = Warning::SharedInterferenceSuggested {
        agreeing: vec!["a--1".into(), "b".into()],
        chi2: 2.0,
        dof: 6,
        p_value: 0.9,
    };
    assert_eq!(
        Words::Cli.warning("c--1", &suggested),
        format!("group 'c--1': {suggested} (--shared-interference)")
    );
    let py = Words::Python.warning("c--1", &suggested);
    assert!(
        py.starts_with("group 'c--1': the other groups' interference estimates agree (a--1, b:")
    );
    assert!(py.ends_with(" (shared_interference=True)"), "{py}");
    let split = Warning::SplitRun {
        parent: "c--1".into(),
        run: 2,
        of: 3,
        change: None,
    };
    assert_eq!(
        Words::Python.warning("c--1#2", &split),
        "group 'c--1#2': run 2 of 3 of group 'c--1' (split by split_runs)"
    );
    assert_eq!(
        Words::Cli.warning("c--1#2", &split),
        "group 'c--1#2': run 2 of 3 of group 'c--1' (split by --split-runs)"
    );
}
