//! Byte spans into spec source text, and their conversion to line/column positions.
//!
//! A [`Span`] is a half-open byte range `start..end` into the source string it was
//! produced from. Spans are cheap (two `u32`s) and carry no reference to the text;
//! [`LineIndex`] turns an offset into a [`Position`] (line and column, both from 1,
//! the column counted in Unicode scalar values) when a human needs to see it.

use std::fmt;

/// A half-open byte range `start..end` into a source text.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    /// The span `start..end`. `end` is clamped to be at least `start`.
    pub fn new(start: usize, end: usize) -> Span {
        let start = clamp_u32(start);
        Span {
            start,
            end: clamp_u32(end).max(start),
        }
    }

    /// An empty span at `offset` (used for "expected something here" errors).
    pub fn point(offset: usize) -> Span {
        Span::new(offset, offset)
    }

    /// The smallest span covering both `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn len(self) -> usize {
        (self.end - self.start) as usize
    }

    pub fn is_empty(self) -> bool {
        self.start == self.end
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

fn clamp_u32(x: usize) -> u32 {
    u32::try_from(x).unwrap_or(u32::MAX)
}

impl fmt::Debug for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

/// A human position in a source text: byte offset, line and column (both from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    pub offset: usize,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Line start offsets of a text, for offset → (line, column) conversion in O(log lines).
#[derive(Clone, Debug)]
pub struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub fn new(text: &'a str) -> LineIndex<'a> {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { text, starts }
    }

    /// The position of byte `offset` (clamped to the text, and moved back to a
    /// character boundary if it falls inside one).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let column = self.text[self.starts[line]..offset].chars().count() + 1;
        Position {
            offset,
            line: line + 1,
            column,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lines_and_chars_from_one() {
        let text = "ab\ncδe\n";
        let idx = LineIndex::new(text);
        assert_eq!(idx.position(0).line, 1);
        assert_eq!(idx.position(0).column, 1);
        assert_eq!(idx.position(3).line, 2);
        assert_eq!(idx.position(3).column, 1);
        // 'e' is after the two-byte 'δ': byte 6, column 3.
        assert_eq!(idx.position(6).column, 3);
        // Inside 'δ' (byte 5) moves back to its start (byte 4, column 2).
        assert_eq!(idx.position(5).column, 2);
        assert_eq!(idx.position(100).offset, text.len());
    }

    #[test]
    fn span_union_and_clamp() {
        let a = Span::new(3, 5);
        let b = Span::new(1, 2);
        assert_eq!(a.to(b), Span::new(1, 5));
        assert_eq!(Span::new(5, 3), Span::point(5));
    }
}
