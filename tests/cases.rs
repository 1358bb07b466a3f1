//! Case files: every built-in case validates and round-trips; bad input gets a message that
//! names the file, line, key, value and what is allowed.

mod common;

use shockbed::case::{self, CaseError, Source, builtin};

fn load(text: &str, overrides: &[&str]) -> Result<case::Case, CaseError> {
    let source = Source {
        origin: "test.toml".into(),
        text: text.into(),
    };
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    case::load(&source, &overrides)
}

const BASE: &str = "name = \"t\"\nmodel = \"infiltration\"\n";

/// The message for a case with `table` appended to the base case.
fn message(table: &str) -> String {
    let err = load(&format!("{BASE}{table}"), &[]).expect_err("the case should be refused");
    err.to_string()
}

#[test]
fn every_builtin_case_validates_and_round_trips_through_show_case() {
    let cases = builtin::all();
    assert!(cases.len() >= 15, "{} built-in cases", cases.len());
    for b in cases {
        assert!(
            !b.description().is_empty(),
            "{}: first line should be a # description",
            b.name
        );
        let case = case::load(&b.source(), &[]).unwrap_or_else(|e| panic!("{}: {e}", b.name));
        let shown = Source {
            origin: "shown".into(),
            text: case.to_toml(),
        };
        assert_eq!(case::load(&shown, &[]).unwrap(), case, "{}", b.name);
    }
    for row in shockbed::theory::table1() {
        for prefix in ["infiltration/", "cmp-pic/"] {
            builtin::find(&format!("{prefix}{}", row.case))
                .expect("a built-in case per Table 1 row");
        }
        for suffix in ["-3d", "-3d-quick"] {
            builtin::find(&format!("cmp-pic/{}{suffix}", row.case))
                .expect("a 3D shock tube per Table 1 row");
        }
    }
}

#[test]
fn show_case_writes_every_default() {
    let case = load(BASE, &[]).unwrap();
    let text = case.to_toml();
    for key in [
        "mu", "P0", "T0", "mach", "P_r_bar", "length", "phi0", "phi_comp", "d_p", "rho_p", "rigid",
        "width", "scheme", "dx", "dt", "adaptive", "t_end", "times",
    ] {
        assert!(
            text.contains(&format!("{key} = ")),
            "show-case lacks {key}:\n{text}"
        );
    }
}

#[test]
fn out_of_range_values_name_key_value_line_and_range() {
    let m = message("[column]\nphi_comp = 0.676\nphi0 = 0.9\n");
    assert_eq!(
        m,
        "test.toml:5: column.phi0 = 0.9: must be below column.phi_comp (0.676)"
    );
    assert!(message("[column]\nphi0 = 1.2\n").contains("column.phi0 = 1.2: must lie in (0, 1)"));
    assert!(
        message("[column]\nphi_comp = 0\n").contains("column.phi_comp = 0: must lie in (0, 1)")
    );
    assert!(
        message("[column]\nlength = -0.5\n").contains("column.length = -0.5: must be positive")
    );
    assert!(message("[time]\nt_end = -1e-3\n").contains("time.t_end = -0.001: must be positive"));
    assert!(message("[gas]\nmu = -1.8e-5\n").contains("gas.mu = -1.8e-5: must be positive"));
    assert!(message("[shock]\nmach = 1.0\n").contains("shock.mach = 1: must be above 1"));
    assert!(message("[front]\nwidth = 0\n").contains("front.width = 0: must be positive"));
    assert!(message("[numerics]\ndt = 0\n").contains("numerics.dt = 0: must be positive"));
    assert!(message("[output]\ntimes = [0.02]\n").contains("output.times = 0.02"));
    let coarse = message("[numerics]\ndx = 5e-3\n");
    assert!(
        coarse.contains("numerics.dx = 0.005: too coarse to resolve the front"),
        "{coarse}"
    );
    assert!(message("[numerics]\ndx = 3e-3\n").contains("whole intervals"));
}

#[test]
fn unknown_keys_and_values_suggest_the_nearest_name() {
    let m = message("[column]\nphio = 0.5\n");
    assert!(
        m.contains("unknown field `phio`") && m.contains("did you mean `phi0`?"),
        "{m}"
    );
    assert!(m.contains("line 4"), "toml's message carries the line: {m}");
    let m = message("[colum]\nphi0 = 0.5\n");
    assert!(m.contains("did you mean `column`?"), "{m}");
    let m = message("[numerics]\nscheme = \"implict\"\n");
    assert!(m.contains("did you mean `implicit`?"), "{m}");
    let m = load("name = \"t\"\nmodel = \"infiltraton\"\n", &[])
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("model = \"infiltraton\"") && m.contains("did you mean `infiltration`?"),
        "{m}"
    );
}

#[test]
fn malformed_and_missing_input_is_refused() {
    let m = load("name = \"t\"\nmodel = \"infiltration\"\n[column\n", &[])
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("test.toml:") && m.contains("line 3"), "{m}");
    let m = load("name = \"t\"\n", &[]).unwrap_err().to_string();
    assert!(m.contains("missing key `model`"), "{m}");
    let m = load("model = \"infiltration\"\n", &[])
        .unwrap_err()
        .to_string();
    assert!(m.contains("missing field `name`"), "{m}");
    let m = load(&format!("{BASE}[column]\nphi0 = \"half\"\n"), &[])
        .unwrap_err()
        .to_string();
    assert!(m.contains("invalid type"), "{m}");
    let err = Source::from_file(std::path::Path::new("/nonexistent/case.toml")).unwrap_err();
    assert!(
        err.to_string()
            .contains("/nonexistent/case.toml: cannot read the case file"),
        "{err}"
    );
    let err = builtin::find("infiltration/C-1.56-0.55x")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("did you mean `infiltration/C-1.56-0.55`?"),
        "{err}"
    );
}

#[test]
fn overrides_apply_and_are_validated() {
    let case = load(BASE, &["column.phi0=0.55", "numerics.scheme=implicit"]).unwrap();
    let case::Case::Infiltration(c) = case else {
        panic!("an infiltration case");
    };
    assert_eq!(c.column.phi0, 0.55);
    let m = load(BASE, &["column.phi0=0.7"]).unwrap_err().to_string();
    assert_eq!(
        m,
        "test.toml (--set): column.phi0 = 0.7: must be below column.phi_comp (0.676)"
    );
    let m = load(BASE, &["column.phio=0.5"]).unwrap_err().to_string();
    assert!(
        m.contains("did you mean `phi0`?") && m.contains("after --set"),
        "{m}"
    );
    let m = load(BASE, &["column.phi0"]).unwrap_err().to_string();
    assert!(m.contains("expected KEY=VALUE"), "{m}");
}
