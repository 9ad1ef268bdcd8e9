//! Reading MURML text: encodings, the DOCTYPE, XML parsing with positions.

use std::cell::RefCell;

use roxmltree::{Document, Node, ParsingOptions};

use crate::diagnostics::{GestuaryError, Pos};

/// Upper bound on XML nodes in one document (a large lexicon has a few
/// thousand).
pub const NODES_LIMIT: u32 = 1_000_000;

/// Decode file bytes to text. The XML declaration's encoding decides:
/// ISO-8859-1 / Latin-1 (and its superset windows-1252 for the printable
/// range) is decoded byte for byte; otherwise the text must be UTF-8.
pub fn decode(file: &str, bytes: &[u8]) -> Result<String, GestuaryError> {
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    if declares_latin1(bytes) {
        return Ok(bytes.iter().map(|&b| char::from(b)).collect());
    }
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_string()),
        Err(e) => {
            let valid = &bytes[..e.valid_up_to()];
            let line = valid.iter().filter(|&&b| b == b'\n').count() as u32 + 1;
            let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let column = std::str::from_utf8(&valid[line_start..])
                .map(|s| s.chars().count())
                .unwrap_or(0) as u32
                + 1;
            Err(GestuaryError::new(
                file,
                Pos { line, column },
                "invalid UTF-8 (declare encoding=\"ISO-8859-1\" in the XML declaration for Latin-1 files)",
            ))
        }
    }
}

fn declares_latin1(bytes: &[u8]) -> bool {
    let head: String = bytes
        .iter()
        .take(200)
        .map(|&b| char::from(b).to_ascii_lowercase())
        .collect();
    if !head.starts_with("<?xml") {
        return false;
    }
    let decl_end = head.find("?>").unwrap_or(head.len());
    let decl = &head[..decl_end];
    let Some(i) = decl.find("encoding") else {
        return false;
    };
    let rest = decl[i + "encoding".len()..].trim_start();
    let Some(rest) = rest.strip_prefix('=') else {
        return false;
    };
    let rest = rest.trim_start().trim_start_matches(['"', '\'']);
    let name: String = rest
        .chars()
        .take_while(|c| !matches!(c, '"' | '\''))
        .collect();
    matches!(
        name.as_str(),
        "iso-8859-1"
            | "iso8859-1"
            | "latin1"
            | "latin-1"
            | "iso_8859-1"
            | "windows-1252"
            | "cp1252"
    )
}

/// Parse XML with the DOCTYPE allowed (its DTD is never fetched) and a node
/// limit.
pub fn parse_xml<'a>(file: &str, text: &'a str) -> Result<Document<'a>, GestuaryError> {
    // Entity expansion and attribute counts are bounded before parsing
    // (the parser itself bounds neither: gestus_xml).
    gestus_xml::check(text, &gestus_xml::Budget::default()).map_err(|e| {
        GestuaryError::new(
            file,
            Pos {
                line: e.line,
                column: e.column,
            },
            e.message,
        )
    })?;
    let options = ParsingOptions {
        allow_dtd: true,
        nodes_limit: NODES_LIMIT,
        entity_resolver: None,
    };
    Document::parse_with_options(text, options).map_err(|e| {
        if let roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode = e {
            // roxmltree puts the end at 1:1; a truncated file is told where it ends.
            let (line, column) = gestus_xml::end_position(text);
            return GestuaryError::new(
                file,
                Pos { line, column },
                "malformed XML: the text ends in the middle of the document (is the file truncated?)",
            );
        }
        let p = e.pos();
        GestuaryError::new(
            file,
            Pos {
                line: p.row,
                column: p.col,
            },
            format!("malformed XML: {e}"),
        )
    })
}

/// The lines of the document being read, so that a position costs a
/// binary search instead of roxmltree's `text_pos_at`, which counts from the
/// start of the text at every call (quadratic over a lexicon's nodes, and
/// over the nodes of a lexicon written on one line).
struct LineIndex {
    /// Address and length of the text the index was made from.
    text: (usize, usize),
    lines: gestus_xml::LineIndex,
}

impl LineIndex {
    fn new(text: &str) -> LineIndex {
        LineIndex {
            text: key(text),
            lines: gestus_xml::LineIndex::new(text),
        }
    }

    fn pos(&self, offset: usize) -> Pos {
        let (line, column) = self.lines.pos(offset);
        Pos { line, column }
    }
}

fn key(text: &str) -> (usize, usize) {
    (text.as_ptr() as usize, text.len())
}

thread_local! {
    /// The index of the document [`with_line_index`] is reading on this
    /// thread. It is valid while that call runs: the document (and so its
    /// text, at that address) is borrowed for the whole call.
    static INDEX: RefCell<Option<LineIndex>> = const { RefCell::new(None) };
}

/// Runs `read` with positions in `doc` found through one index of its lines
/// (made by one pass over the text); nested calls keep the outer index
/// until they return, even when `read` panics.
pub fn with_line_index<R>(doc: &Document, read: impl FnOnce() -> R) -> R {
    struct Restore(Option<LineIndex>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let outer = self.0.take();
            INDEX.with(|i| *i.borrow_mut() = outer);
        }
    }
    let index = LineIndex::new(doc.input_text());
    let _restore = Restore(INDEX.with(|i| i.borrow_mut().replace(index)));
    read()
}

/// Position of byte `offset` of `node`'s document.
fn pos_at(node: Node, offset: usize) -> Pos {
    let text = node.document().input_text();
    let indexed = INDEX.with(|i| {
        i.borrow()
            .as_ref()
            .filter(|index| index.text == key(text))
            .map(|index| index.pos(offset))
    });
    indexed.unwrap_or_else(|| {
        let p = node.document().text_pos_at(offset);
        Pos {
            line: p.row,
            column: p.col,
        }
    })
}

/// Position of a node's start.
pub fn node_pos(node: Node) -> Pos {
    pos_at(node, node.range().start)
}

/// Position of an attribute's value (or of the node when absent).
pub fn attr_pos(node: Node, name: &str) -> Pos {
    match node.attribute_node(name) {
        Some(a) => pos_at(node, a.range_value().start),
        None => node_pos(node),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexed_positions_agree_with_roxmltree() {
        let text = "<a>\n  <b x=\"1\"/>\n\t<çé y='2'>\n<c/></çé>\n</a>";
        let doc = parse_xml("x.xml", text).unwrap();
        let plain: Vec<Pos> = doc
            .descendants()
            .flat_map(|n| [node_pos(n), attr_pos(n, "x"), attr_pos(n, "y")])
            .collect();
        let indexed: Vec<Pos> = with_line_index(&doc, || {
            doc.descendants()
                .flat_map(|n| [node_pos(n), attr_pos(n, "x"), attr_pos(n, "y")])
                .collect()
        });
        assert_eq!(plain, indexed);
        // `<c/>` on line 4, `y`'s value on line 3 after a tab and two
        // two-byte characters.
        let c = doc.descendants().find(|n| n.has_tag_name("c")).unwrap();
        assert_eq!(
            with_line_index(&doc, || node_pos(c)),
            Pos { line: 4, column: 1 }
        );
        let e = doc.descendants().find(|n| n.has_tag_name("çé")).unwrap();
        assert_eq!(
            with_line_index(&doc, || attr_pos(e, "y")),
            Pos { line: 3, column: 9 }
        );
    }

    #[test]
    fn latin1_is_decoded_byte_for_byte() {
        let bytes = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\" ?>\n<a>Gr\xfc\xdfe</a>";
        let text = decode("x.xml", bytes).unwrap();
        assert!(text.ends_with("<a>Grüße</a>"));
        let doc = parse_xml("x.xml", &text).unwrap();
        assert_eq!(doc.root_element().text(), Some("Grüße"));
    }

    #[test]
    fn invalid_utf8_names_line_and_column() {
        let bytes = b"<a>\n  ok\xff</a>";
        let e = decode("y.xml", bytes).unwrap_err();
        assert_eq!((e.line, e.column), (2, 5));
        assert!(e.to_string().starts_with("y.xml:2:5: invalid UTF-8"));
    }

    #[test]
    fn doctype_is_accepted_and_not_fetched() {
        let text = "<?xml version=\"1.0\" standalone=\"no\"?>\n<!DOCTYPE definition SYSTEM \"./utterances.dtd\">\n<definition/>";
        let doc = parse_xml("u.us", text).unwrap();
        assert_eq!(doc.root_element().tag_name().name(), "definition");
    }

    #[test]
    fn malformed_xml_has_position() {
        let e = parse_xml("m.xml", "<a>\n<b></c></a>").unwrap_err();
        assert_eq!(e.file, "m.xml");
        assert_eq!(e.line, 2);
        assert!(e.message.starts_with("malformed XML"), "{}", e.message);
    }
}
