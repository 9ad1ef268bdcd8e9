//! Bad input: every error names file, line and column.

use gestus_gestuary::{read_bytes, read_str};

fn err(text: &str) -> String {
    read_str("bad.xml", text).unwrap_err().to_string()
}

#[test]
fn malformed_xml() {
    let e = read_str("bad.xml", "<gestures>\n  <gesture id=\"a\">\n</gestures>").unwrap_err();
    assert_eq!(e.file, "bad.xml");
    assert_eq!(e.line, 3);
    assert!(e.message.starts_with("malformed XML"), "{e}");
}

#[test]
fn unknown_slot_names_the_attribute_position() {
    let text = "<gestures>\n<gesture id=\"a\"><constraints>\n  <static slot=\"HandShap\" value=\"BSfist\"/>\n</constraints></gesture></gestures>";
    let e = read_str("bad.xml", text).unwrap_err();
    assert_eq!((e.line, e.column), (3, 17));
    assert!(e.message.starts_with("unknown slot `HandShap`"), "{e}");
    assert!(e.message.contains("nearest: HandShape"), "{e}");
}

#[test]
fn missing_required_values() {
    assert_eq!(
        err("<gestures>\n<gesture><constraints><static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture></gestures>"),
        "bad.xml:2:1: <gesture> is missing the required attribute `id`"
    );
    assert_eq!(
        err("<gestures><gesture id=\"a\"><constraints>\n   <static slot=\"HandShape\"/></constraints></gesture></gestures>"),
        "bad.xml:2:4: <static> is missing the required attribute `value`"
    );
    assert_eq!(
        err("<gestures><gesture id=\"a\"><constraints><dynamic slot=\"HandLocation\"><dynamicElement type=\"linear\">\n<value type=\"start\"/></dynamicElement></dynamic></constraints></gesture></gestures>"),
        "bad.xml:2:1: <value> is missing the required attribute `name`"
    );
    assert_eq!(
        err("<gestures><gesture id=\"a\"><constraints>\n<symmetrical symmetry=\"SymMS\"><static slot=\"HandShape\" value=\"BSfist\"/></symmetrical></constraints></gesture></gestures>"),
        "bad.xml:2:1: <symmetrical> is missing the required attribute `dominant`"
    );
    assert_eq!(
        err("<gestures><gesture id=\"a\"></gesture></gestures>"),
        "bad.xml:1:11: gesture `a` has no <constraints>"
    );
}

#[test]
fn unexpected_elements_and_numbers() {
    let e = err("<gestures><gesture id=\"a\"><constraints>\n  <paralel/></constraints></gesture></gestures>");
    assert!(
        e.starts_with("bad.xml:2:3: unexpected <paralel>; expected <parallel>"),
        "{e}"
    );
    let e = err("<definition><utterance><behaviorspec><gesture id=\"a\">\n<timing onset=\"one\" end=\"2\"/><constraints><static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture></behaviorspec></utterance></definition>");
    assert_eq!(
        e,
        "bad.xml:2:16: attribute `onset` must be a number, found `one`"
    );
    let e = err("<unknown/>");
    assert!(
        e.starts_with("bad.xml:1:1: unexpected root element <unknown>"),
        "{e}"
    );
}

#[test]
fn latin1_declared_file_is_decoded() {
    let mut bytes = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\" ?>\n<gestures>\n<!-- Gr\xfc\xdfe -->\n<gesture id=\"gru\xdf\"><function name=\"greeting\"/><constraints><static slot=\"HandShape\" value=\"BSflat\"/></constraints></gesture></gestures>".to_vec();
    let p = read_bytes("latin.xml", &bytes).unwrap();
    assert_eq!(p.value.gestures()[0].id, "gruß");
    // The same bytes without the declaration are not UTF-8.
    bytes.drain(..bytes.iter().position(|&b| b == b'\n').unwrap());
    let e = read_bytes("latin.xml", &bytes).unwrap_err();
    assert!(
        e.to_string().starts_with("latin.xml:3:8: invalid UTF-8"),
        "{e}"
    );
}

#[test]
fn unknown_symbols_in_attributes_are_warnings_not_errors() {
    let text = "<gestures><gesture id=\"a\"><constraints>\n<symmetrical dominant=\"right_arm\" symmetry=\"SymMSS\"><static slot=\"HandShape\" value=\"BSfist\" scope=\"rihgt_arm\"/></symmetrical></constraints></gesture></gestures>";
    let p = read_str("w.xml", text).unwrap();
    assert_eq!(p.warnings.len(), 2, "{:?}", p.warnings);
    assert!(p.warnings[0]
        .to_string()
        .starts_with("w.xml:2:45: warning: unknown symmetry `SymMSS`"));
    assert!(p.warnings[1]
        .message
        .contains("unknown scope `rihgt_arm`; nearest known: right_arm"));
}

#[test]
fn timings_outside_the_time_gestus_handles_name_the_attribute_in_readable_numbers() {
    let gesture = |onset: &str, end: &str| {
        format!("<gestures><gesture id=\"a\">\n  <timing onset=\"{onset}\" end=\"{end}\"/><constraints><static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture></gestures>")
    };
    assert_eq!(
        err(&gesture("-1e308", "3.0")),
        "bad.xml:2:18: timing onset -1e308 s is outside 0 to 1e6 s (seconds from the utterance's start)"
    );
    assert_eq!(
        err(&gesture("1", "2e6")),
        "bad.xml:2:26: timing end 2e6 s is outside 0 to 1e6 s (seconds from the utterance's start)"
    );
    assert!(read_str("ok.xml", &gesture("1", "999999")).is_ok());
}

/// A lexicon generated on one line (no newline in 200 kB): every position is
/// on line 1, and columns count characters, wide ones too.
#[test]
fn positions_on_one_long_line_count_characters() {
    let gesture = |i: usize| {
        format!(
            "<!-- Geste n° {i} --><gesture id=\"g{i}\"><constraints><static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture>"
        )
    };
    let mut text = String::from("<gestures>");
    let mut i = 0;
    while text.len() < 200_000 {
        text.push_str(&gesture(i));
        i += 1;
    }
    // The last one names a slot that does not exist.
    let bad = text.len() + "<gesture id=\"last\"><constraints><static slot=\"".len();
    text.push_str("<gesture id=\"last\"><constraints><static slot=\"HandShap\" value=\"BSfist\"/></constraints></gesture></gestures>");
    assert!(!text.contains('\n'));
    let e = read_str("one-line.xml", &text).unwrap_err();
    let column = text[..bad].chars().count() as u32 + 1;
    assert!(
        column < bad as u32,
        "the text has wide characters before it"
    );
    assert_eq!((e.line, e.column), (1, column), "{e}");
    // Without the bad gesture the lexicon reads, and each constraint is
    // placed where its element starts.
    let good = format!(
        "{}</gestures>",
        &text[..text.rfind("<gesture id=\"last\"").unwrap()]
    );
    let lexicon = match read_str("one-line.xml", &good).unwrap().value {
        gestus_gestuary::MurmlDocument::Lexicon(g) => g,
        other => panic!("not a lexicon: {other:?}"),
    };
    assert_eq!(lexicon.len(), i);
    let element = good.rfind("<static").unwrap();
    let value = good.rfind("BSfist").unwrap();
    let column = |offset: usize| good[..offset].chars().count() as u32 + 1;
    match &lexicon[i - 1].constraints[..] {
        [gestus_gestuary::Node::Static(c)] => {
            assert_eq!((c.pos.line, c.pos.column), (1, column(element)));
            assert_eq!((c.value_pos.line, c.value_pos.column), (1, column(value)));
        }
        other => panic!("one static constraint expected: {other:?}"),
    }
}
