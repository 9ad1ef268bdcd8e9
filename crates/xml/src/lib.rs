//! gestus-xml: what an XML text may cost before it is parsed, and the line
//! and column of a place in it.
//!
//! The readers (BML in the planner, MURML in the gestuary) parse with
//! roxmltree, which expands internal entities without a size limit (a 69 KB
//! text with one 60 KB entity used 3,000 times is 180 MB of text) and
//! checks each attribute against every earlier one of its element (100,000
//! attributes: 5 × 10⁹ comparisons). One linear pass over the text first
//! finds both and refuses them with the place they start: an element may
//! have at most [`Budget::max_attributes`] attributes, and the text with its
//! entities expanded may be at most [`Budget::expansion_factor`] times the
//! input plus [`Budget::expansion_slack`], and never more than
//! [`Budget::max_expanded`].
//!
//! The pass knows just enough XML for that: comments, CDATA, processing
//! instructions, the DOCTYPE's internal subset with its `<!ENTITY>`
//! declarations, tags and their quoted attribute values, and references.
//! Whether the text is well-formed is left to the parser.
//!
//! Both readers place what they report through one [`LineIndex`] of the
//! text, in time logarithmic in its length.

mod lines;
mod scan;

pub use lines::LineIndex;
pub use scan::check;

/// Line and column (1-based, in characters) just after the text's last
/// character: where a truncated document ends, for a parser that reports
/// an unexpected end at the start.
pub fn end_position(text: &str) -> (u32, u32) {
    let line = text.bytes().filter(|&b| b == b'\n').count() + 1;
    let last_line = text.rfind('\n').map_or(text, |i| &text[i + 1..]);
    let column = last_line.chars().count() + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(column).unwrap_or(u32::MAX),
    )
}

/// The limits [`check`] enforces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Attributes one element may have.
    pub max_attributes: usize,
    /// The expanded text may be this many times the input ...
    pub expansion_factor: usize,
    /// ... plus this many bytes ...
    pub expansion_slack: usize,
    /// ... and never more than this many bytes.
    pub max_expanded: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_attributes: 256,
            expansion_factor: 8,
            expansion_slack: 64 * 1024,
            max_expanded: 16 * 1024 * 1024,
        }
    }
}

impl Budget {
    /// The most expanded text allowed for an input of `input` bytes.
    pub fn expanded_limit(&self, input: usize) -> usize {
        input
            .saturating_mul(self.expansion_factor)
            .saturating_add(self.expansion_slack)
            .min(self.max_expanded)
    }
}

/// A text over its budget: why, and where (1-based line and column, in
/// characters) the element or reference that crossed it starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OverBudget {
    pub message: String,
    pub line: u32,
    pub column: u32,
}

impl std::fmt::Display for OverBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for OverBudget {}

#[cfg(test)]
mod tests {
    #[test]
    fn the_end_position_is_after_the_last_character() {
        assert_eq!(super::end_position(""), (1, 1));
        assert_eq!(super::end_position("<bml>\n  <gesté"), (2, 9));
        assert_eq!(super::end_position("<a>\n"), (2, 1));
    }
}
