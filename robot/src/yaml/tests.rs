use super::*;

fn scalar_value(text: &str) -> ScalarValue {
    resolve_plain(text)
}

#[test]
fn core_schema_numbers() {
    for (text, value) in [
        ("1", 1.0),
        ("-2.5", -2.5),
        ("+3.", 3.0),
        (".5", 0.5),
        ("1e-7", 1e-7),
        ("-0.0", -0.0),
        ("0x1F", 31.0),
        ("0o17", 15.0),
        ("1E3", 1000.0),
    ] {
        assert_eq!(scalar_value(text), ScalarValue::Number(value), "{text}");
    }
    assert_eq!(
        parse_core_number("-.inf"),
        Some(f64::NEG_INFINITY),
        "negative infinity"
    );
    assert!(parse_core_number(".NaN").is_some_and(f64::is_nan));
    for text in [
        "inf", "nan", "1_000", "1.2.3", "e5", ".", "-", "1e", "+.nan", "0x", "abc",
    ] {
        assert_eq!(scalar_value(text), ScalarValue::String, "{text}");
    }
    assert_eq!(scalar_value("~"), ScalarValue::Null);
    assert_eq!(scalar_value("True"), ScalarValue::Bool(true));
}

#[test]
fn a_number_is_described_as_written_in_backticks() {
    for (text, described) in [
        ("0.", "the number `0.`"),
        ("-2.5", "the number `-2.5`"),
        ("0x1F", "the number `0x1F`"),
    ] {
        let docs = parse_yaml(text).unwrap();
        assert_eq!(describe(&docs[0]), described, "{text}");
    }
    // a message ending with the value does not end with a period
    let e = crate::load::load_robot_str(" 0.", std::path::Path::new("r.yaml")).unwrap_err();
    assert_eq!(
        e.diagnostics()[0].message(),
        "expected a robot (a mapping), found the number `0.`"
    );
}

#[test]
fn positions_are_one_based_and_point_at_values() {
    let docs = parse_yaml("a: 1\nb:\n  c: [1, 2]\n").unwrap();
    let NodeKind::Map(entries) = &docs[0].kind else {
        panic!("not a map")
    };
    assert_eq!(docs[0].pos, SourcePos::new(1, 1));
    assert_eq!(entries[0].value.pos, SourcePos::new(1, 4));
    assert_eq!(entries[1].value.pos, SourcePos::new(3, 3)); // first key of the block map
    let NodeKind::Map(inner) = &entries[1].value.kind else {
        panic!("not a map")
    };
    assert_eq!(inner[0].value.pos, SourcePos::new(3, 6));
}

#[test]
fn aliases_expand_and_quoted_scalars_stay_strings() {
    let docs = parse_yaml("a: &v [1, 2, 3]\nb: *v\nc: \"1.0\"\n").unwrap();
    let NodeKind::Map(entries) = &docs[0].kind else {
        panic!("not a map")
    };
    assert_eq!(entries[0].value.kind, entries[1].value.kind);
    assert_eq!(entries[1].value.pos, SourcePos::new(2, 4));
    assert!(matches!(
        &entries[2].value.kind,
        NodeKind::Scalar(Scalar {
            value: ScalarValue::String,
            ..
        })
    ));
}

#[test]
fn deep_nesting_and_alias_bombs_are_refused_not_crashing() {
    let err = parse_yaml(&"[".repeat(100)).unwrap_err();
    assert!(
        err.message.contains("nested more than 64"),
        "{}",
        err.message
    );
    let err = parse_yaml(&"- ".repeat(20_000)).unwrap_err();
    assert!(
        err.message.contains("nested more than 64"),
        "{}",
        err.message
    );
    // yaml-rust2's scanner has its own limit for flow collections.
    let err = parse_yaml(&"[".repeat(100_000)).unwrap_err();
    assert!(err.message.contains("recursion limit"), "{}", err.message);

    let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
    for i in 0..8 {
        let prev = if i == 0 {
            "a".to_owned()
        } else {
            format!("l{}", i - 1)
        };
        bomb.push_str(&format!(
            "l{i}: &l{i} [*{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}]\n"
        ));
    }
    let err = parse_yaml(&bomb).unwrap_err();
    assert!(err.message.contains("too large"), "{}", err.message);
}

#[test]
fn syntax_error_has_position() {
    let err = parse_yaml("a: [1, 2\nb: 3\n").unwrap_err();
    assert!(
        err.message.starts_with("yaml syntax error"),
        "{}",
        err.message
    );
    assert!(err.pos.line >= 1);
}

#[test]
fn a_bom_is_skipped_and_a_nul_is_refused() {
    let docs = parse_yaml("\u{feff}name: arm\n").unwrap();
    let NodeKind::Map(entries) = &docs[0].kind else {
        panic!("{docs:?}")
    };
    assert_eq!(entries[0].key, "name");
    assert_eq!(entries[0].key_pos, SourcePos::new(1, 1));
    let err = parse_yaml("name: arm\nmass: 1\0.5\n").unwrap_err();
    assert_eq!(err.pos, SourcePos::new(2, 8));
    assert_eq!(err.message, "the text holds a NUL character");
}

#[test]
fn core_tags_are_checked_against_their_schema() {
    let value = |t: &str| match &parse_yaml(t).unwrap()[0].kind {
        NodeKind::Scalar(s) => s.value,
        other => panic!("{other:?}"),
    };
    assert_eq!(value("!!int 12"), ScalarValue::Number(12.0));
    assert_eq!(value("!!int 0x1F"), ScalarValue::Number(31.0));
    assert_eq!(value("!!float 1"), ScalarValue::Number(1.0));
    let err = parse_yaml("!!int 1.5").unwrap_err();
    assert_eq!(err.message, "`!!int` value `1.5` is not a whole number");
    assert!(parse_yaml("!!int 1e3").is_err());
    assert!(parse_yaml("!!float x").is_err());
    assert!(is_core_integer("-12") && is_core_integer("0o17") && !is_core_integer("0o19"));
    assert!(!is_core_integer("") && !is_core_integer("+") && !is_core_integer("1_0"));
}

#[test]
fn overrides_need_a_value() {
    let mut root = parse_yaml("trials: 50\n").unwrap().remove(0);
    let err = apply_override(&mut root, "trials=", Source::Override(0)).unwrap_err();
    assert!(err.starts_with("`trials` has no value"), "{err}");
    assert!(apply_override(&mut root, "trials= ", Source::Override(0)).is_err());
    apply_override(&mut root, "trials=~", Source::Override(0)).unwrap();
    apply_override(&mut root, "pso.w_u=0.01", Source::Override(1)).unwrap();
    let NodeKind::Map(entries) = &root.kind else {
        panic!()
    };
    assert!(entries[0].value.is_null());
    assert_eq!(entries[1].key, "pso");
    assert_eq!(entries[1].key_source, Source::Override(1));
}

#[test]
fn suggestions_catch_typos_only() {
    let names = ["mass", "com", "inertia"];
    assert_eq!(suggest("mas", names), Some("mass"));
    assert_eq!(suggest("inertial", names), Some("inertia"));
    assert_eq!(suggest("Mass", names), Some("mass"));
    assert_eq!(suggest("colour", names), None);
}
