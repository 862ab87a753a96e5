//! Bad input in a sweep file is refused when the file is read, with the key that is at
//! fault and a cause the user can act on: every key has an upper bound where one is
//! needed (a value that would never finish), ranges that no number can hold, physically
//! absurd states, and the messages that used to name the wrong cause.

use lbsweep::sweep::SweepSpec;

/// The error of `text`: its key and message.
fn refused(text: &str) -> (String, String) {
    let e = SweepSpec::parse(text, "t.toml").expect_err("refused");
    (e.key.clone(), e.to_string())
}

fn assert_refused(text: &str, key: &str, words: &str) {
    let (k, m) = refused(text);
    assert_eq!(k, key, "{m}");
    assert!(m.contains(words), "{m:?} should say {words:?}");
}

const BIF: &str = "[bifurcation]\nmach_values = [0.32]\n";

#[test]
fn keys_that_would_never_finish_have_bounds() {
    assert_refused(&format!("[run]\ntransient = 1e300\n{BIF}"), "run.transient", "between 0 and 1e7");
    assert_refused(&format!("[integrator]\nevent_samples = 100000000\n{BIF}"), "integrator.event_samples", "between 1 and 64");
    assert_refused(
        "[[runs]]\nlabel = \"a\"\nmach = 0.32\nalpha0 = 0.1\ntransient = 1e12\n",
        "runs[0].transient",
        "between 0 and 1e7",
    );
    // The bounds leave every ordinary value alone.
    SweepSpec::parse(&format!("[run]\ntransient = 5e6\n[integrator]\nevent_samples = 64\n{BIF}"), "t.toml").unwrap();
}

#[test]
fn ranges_no_number_holds_and_absurd_states_are_input_errors() {
    // (Each bound of a state's range is within the state's magnitude bound first.)
    assert_refused(
        "[samples]\nmach = 0.32\nn = 10\nranges = { x1 = [-1.7e308, 1.7e308] }\n",
        "samples.ranges.x1",
        "|x1| must be <= 100 (an aerodynamic state in units of the normal force coefficient; got -1.7e308)",
    );
    assert_refused(
        "[basins]\nmach = 0.32\nx = { from = -1.7e308, to = 1.7e308, points = 3 }\ny = { from = 0.0, to = 0.1, points = 3 }\n",
        "basins.x",
        "wider than a number can hold",
    );
    assert_refused(
        "[basins]\nmach = 0.32\nbase = { x2 = 1e300 }\nx = { from = 0.0, to = 0.1, points = 3 }\ny = { from = 0.0, to = 0.1, points = 3 }\n",
        "basins.base.x2",
        "|x2| must be <= 100",
    );
    assert_refused(
        "[samples]\nmach = 0.32\nn = 10\nranges = { x1 = [-1e300, 1e300] }\n",
        "samples.ranges.x1",
        "|x1| must be <= 100",
    );
    assert_refused(
        "[basins]\nmach = 0.32\nx = { from = 0.0, to = 4.0, points = 3 }\ny = { from = 0.0, to = 0.1, points = 3 }\n",
        "basins.x",
        "pitch angle",
    );
}

#[test]
fn messages_name_the_cause() {
    // A run id as the user wrote it, not as the parser's type.
    let (_, m) = refused(
        "[basins]\nmach = 0.32\nbase = { sweep = \"out/x\", run_id = -1 }\nx = { from = 0.0, to = 0.1, points = 3 }\ny = { from = 0.0, to = 0.1, points = 3 }\n",
    );
    assert!(m.contains("(got -1)") && !m.contains("Integer"), "{m}");
    // A section given as a bare name says what a section looks like.
    let (_, m) = refused(&format!("[output]\nsection = \"x14\"\n{BIF}"));
    assert!(m.contains("component = \"x14\"") && !m.contains("SectionKeys"), "{m}");
    // A repeated Mach value is refused in a bifurcation sweep as in a basin sweep.
    assert_refused("[bifurcation]\nmach_values = [0.32, 0.32]\n", "bifurcation.mach_values", "appears twice");
    // κ so large that the forcing overflows is named as κ, not as a NaN state.
    assert_refused(&format!("[model]\nkappa = 1e300\n{BIF}"), "model.kappa", "<= 1000");
}
