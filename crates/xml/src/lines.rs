//! Lines and columns of byte offsets in a text, as editors count them
//! (1-based; a column is a character, not a byte).

/// The line starts of a text and where its characters of more than one byte
/// lie, so that a position costs two binary searches. Counting the
/// characters from the line start instead would make every position on a
/// line of megabytes (a generated file on one line) cost the whole line, and
/// reading such a file quadratic in its length.
#[derive(Debug, Clone)]
pub struct LineIndex {
    len: usize,
    line_starts: Vec<usize>,
    /// Each character of more than one byte: where it starts, and the bytes
    /// beyond one of it and of all before it.
    wide: Vec<(usize, usize)>,
}

impl LineIndex {
    /// One pass over `text`.
    pub fn new(text: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let mut wide = Vec::new();
        if !text.is_ascii() {
            let mut extra = 0;
            for (i, c) in text.char_indices().filter(|(_, c)| c.len_utf8() > 1) {
                extra += c.len_utf8() - 1;
                wide.push((i, extra));
            }
        }
        Self {
            len: text.len(),
            line_starts,
            wide,
        }
    }

    /// Bytes beyond one of the characters that start before byte `offset`.
    fn extra_before(&self, offset: usize) -> usize {
        match self.wide.partition_point(|&(start, _)| start < offset) {
            0 => 0,
            k => self.wide[k - 1].1,
        }
    }

    /// Line and column of byte `offset` (past the end: the end). An offset
    /// inside a character counts that character as begun.
    pub fn pos(&self, offset: usize) -> (u32, u32) {
        let offset = offset.min(self.len);
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let column =
            (offset - start).saturating_sub(self.extra_before(offset) - self.extra_before(start));
        (
            u32::try_from(line + 1).unwrap_or(u32::MAX),
            u32::try_from(column + 1).unwrap_or(u32::MAX),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_lines_and_character_columns() {
        let text = "ab\nçd\n\nx";
        let index = LineIndex::new(text);
        assert_eq!(index.pos(0), (1, 1));
        assert_eq!(index.pos(2), (1, 3));
        assert_eq!(index.pos(3), (2, 1));
        // 'ç' is two bytes but one column.
        assert_eq!(index.pos(5), (2, 2));
        assert_eq!(index.pos(7), (3, 1));
        assert_eq!(index.pos(8), (4, 1));
        assert_eq!(index.pos(100), (4, 2));
    }

    #[test]
    fn columns_count_characters_after_wide_ones_on_one_long_line() {
        let text = format!("{}\n{}x", "é".repeat(1000), "ab€".repeat(500));
        let index = LineIndex::new(&text);
        // Line 1 ends after 2,000 bytes of 1,000 characters.
        assert_eq!(index.pos(2000), (1, 1001));
        // 'x' follows 500 x 5 bytes of 1,500 characters on line 2.
        assert_eq!(index.pos(2001 + 2500), (2, 1501));
        // The first euro sign (after "ab") and what follows it.
        assert_eq!(index.pos(2001 + 2), (2, 3));
        assert_eq!(index.pos(2001 + 5), (2, 4));
    }

    #[test]
    fn every_offset_agrees_with_counting_characters() {
        let text = "a€\nçé x\u{1F600}y\n\nzz";
        let index = LineIndex::new(text);
        for (offset, _) in text.char_indices().chain([(text.len(), ' ')]) {
            let before = &text[..offset];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let column = text[line_start..offset].chars().count() + 1;
            assert_eq!(index.pos(offset), (line as u32, column as u32), "{offset}");
        }
    }
}
