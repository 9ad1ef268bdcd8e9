//! Positions in the text a user wrote: 1-based line and column (columns count
//! characters, as editors do).

use std::fmt;

/// A line and column in an input file, both 1-based.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SourcePos {
    pub line: u32,
    pub column: u32,
}

impl SourcePos {
    pub fn new(line: u32, column: u32) -> Self {
        Self { line, column }
    }
}

impl fmt::Display for SourcePos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Maps byte offsets of a parsed text back to lines and columns of the
/// original text. `shift` bytes were prepended to the original before parsing
/// (a wrapper element around several top-level `<bml>` blocks).
pub(crate) struct LineIndex {
    lines: gestus_xml::LineIndex,
    shift: usize,
}

impl LineIndex {
    pub fn new(text: &str, shift: usize) -> Self {
        Self {
            lines: gestus_xml::LineIndex::new(text),
            shift,
        }
    }

    /// The position of byte `offset` of the parsed text.
    pub fn pos(&self, offset: usize) -> SourcePos {
        let (line, column) = self.lines.pos(offset.saturating_sub(self.shift));
        SourcePos::new(line, column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prepended_wrapper_is_subtracted() {
        let index = LineIndex::new("<bml/>", 5);
        assert_eq!(index.pos(5), SourcePos::new(1, 1));
        assert_eq!(index.pos(6), SourcePos::new(1, 2));
    }
}
