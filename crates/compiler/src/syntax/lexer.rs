//! Lexical rules of the spec language, as small `nom` parsers over `&str`.
//!
//! There is no separate token stream: the parser calls these where a token may
//! occur, because Spot's lexing is context-dependent (`XFa` is `X F a` where an
//! operand is expected, and `aUb` is one name, but `a Ub` is `a U b` because only an
//! operator can follow an operand). The rules, as in `grammar/hint2.ebnf`:
//!
//! - a *word* is `[A-Za-z_][A-Za-z0-9_.]*`, taken whole;
//! - where an operand is expected, a word starting with `F`, `G` or `X` whose
//!   second character is not a digit is that prefix operator, and lexing resumes
//!   after the letter (`GFp0` is `G F p0`; `X0` and `F1x` are names);
//! - where an operator is expected, `U`, `R`, `V`, `W`, `M` are operators even when
//!   glued to what follows (`a Ub` is `a U b`);
//! - `true`/`false` (any case) and the word operators are keywords;
//! - anything else may be double-quoted, with `\` escaping the next character.

use nom::IResult;
use nom::bytes::complete::take_while;

use super::error::PErr;

pub(crate) type Res<'a, T> = IResult<&'a str, T, PErr>;

pub(crate) fn is_word_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

pub(crate) fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '.'
}

/// The maximal word at the start of `i`, if any (no whitespace skipping).
pub(crate) fn word(i: &str) -> Option<&str> {
    let mut chars = i.char_indices();
    match chars.next() {
        Some((_, c)) if is_word_start(c) => {}
        _ => return None,
    }
    let end = chars
        .find(|&(_, c)| !is_word_char(c))
        .map_or(i.len(), |(k, _)| k);
    Some(&i[..end])
}

/// Does the word read as a prefix-operator letter (`F`, `G`, `X`) where an
/// operand is expected? (`F`, `Fa`, `GFp`: yes; `F0`, `X1y`: no, those are names.)
pub(crate) fn starts_with_prefix_letter(w: &str) -> bool {
    let mut cs = w.chars();
    matches!(cs.next(), Some('F' | 'G' | 'X')) && !cs.next().is_some_and(|c| c.is_ascii_digit())
}

pub(crate) fn is_bool_word(w: &str) -> Option<bool> {
    if w.eq_ignore_ascii_case("true") {
        Some(true)
    } else if w.eq_ignore_ascii_case("false") {
        Some(false)
    } else {
        None
    }
}

/// Word operators that take one operand.
pub(crate) const PREFIX_WORDS: [&str; 4] = ["not", "next", "eventually", "always"];

/// Word operators that take two operands.
pub(crate) const BINARY_WORDS: [&str; 8] = [
    "implies", "iff", "or", "xor", "and", "until", "unless", "release",
];

/// Single-letter binary operators.
pub(crate) const BINARY_LETTERS: [char; 5] = ['U', 'R', 'V', 'W', 'M'];

/// Is `w` reserved (cannot be a bare name anywhere)?
pub(crate) fn is_keyword(w: &str) -> bool {
    is_bool_word(w).is_some()
        || PREFIX_WORDS.contains(&w)
        || BINARY_WORDS.contains(&w)
        || w == "let"
}

/// Can `name` be written without quotes and read back as that one name?
pub fn is_bare_name(name: &str) -> bool {
    let single_letter_op = name.len() == 1 && name.starts_with(BINARY_LETTERS);
    word(name) == Some(name)
        && !is_keyword(name)
        && !starts_with_prefix_letter(name)
        && !single_letter_op
}

/// Skips whitespace and comments (`// …`, `# …` to the end of the line; `/* … */`,
/// nestable). Returns the rest, or `Err(offset_from_end)` of an unclosed `/*`.
pub(crate) fn skip_trivia(mut i: &str) -> Result<&str, &str> {
    loop {
        let t = i.trim_start();
        if t.starts_with("//") || t.starts_with('#') {
            i = t.find('\n').map_or("", |k| &t[k + 1..]);
        } else if t.starts_with("/*") {
            let mut depth = 0usize;
            let mut rest = t;
            loop {
                if rest.is_empty() {
                    return Err(t);
                } else if rest.starts_with("/*") {
                    depth += 1;
                    rest = &rest[2..];
                } else if rest.starts_with("*/") {
                    depth -= 1;
                    rest = &rest[2..];
                    if depth == 0 {
                        break;
                    }
                } else {
                    let n = rest.chars().next().map_or(1, char::len_utf8);
                    rest = &rest[n..];
                }
            }
            i = rest;
        } else {
            return Ok(t);
        }
    }
}

/// A number literal: `digits ('.' digits)? ([eE] [+-]? digits)?`. Returns its text.
pub(crate) fn number_text(i: &str) -> Res<'_, &str> {
    let digits = |s: &str| s.bytes().take_while(u8::is_ascii_digit).count();
    let mut n = digits(i);
    if n == 0 {
        return Err(nom::Err::Error(PErr::Expected {
            remaining: i.len(),
            expected: "a number",
        }));
    }
    let b = i.as_bytes();
    if b.get(n) == Some(&b'.') {
        let f = digits(&i[n + 1..]);
        if f > 0 {
            n += 1 + f;
        }
    }
    if matches!(b.get(n), Some(b'e' | b'E')) {
        let mut k = n + 1;
        if matches!(b.get(k), Some(b'+' | b'-')) {
            k += 1;
        }
        let e = digits(&i[k..]);
        if e > 0 {
            n = k + e;
        }
    }
    Ok((&i[n..], &i[..n]))
}

/// The body of a double-quoted name, after the opening quote. `Ok((rest, name))`, or
/// `Err(())` if the input ends first.
pub(crate) fn quoted_body(i: &str) -> Result<(&str, String), ()> {
    let mut out = String::new();
    let mut chars = i.char_indices();
    while let Some((k, c)) = chars.next() {
        match c {
            '"' => return Ok((&i[k + 1..], out)),
            '\\' => match chars.next() {
                Some((_, e)) => out.push(e),
                None => return Err(()),
            },
            c => out.push(c),
        }
    }
    Err(())
}

/// Writes `name` double-quoted, escaping `"` and `\`.
pub fn quote(name: &str) -> String {
    let mut s = String::with_capacity(name.len() + 2);
    s.push('"');
    for c in name.chars() {
        if c == '"' || c == '\\' {
            s.push('\\');
        }
        s.push(c);
    }
    s.push('"');
    s
}

/// Takes spaces and tabs only (used inside brackets).
pub(crate) fn blanks(i: &str) -> Res<'_, &str> {
    take_while(|c: char| c.is_whitespace())(i)
}

/// The byte length of the token [`describe`] describes (0 at the end of input).
pub(crate) fn describe_len(i: &str) -> usize {
    if let Some(w) = word(i) {
        return w.len();
    }
    if let Ok((_, n)) = number_text(i) {
        return n.len();
    }
    i.chars().next().map_or(0, char::len_utf8)
}

/// A short description of what starts at `i`, for "unexpected …" messages.
pub(crate) fn describe(i: &str) -> String {
    if i.is_empty() {
        return "end of input".to_string();
    }
    if let Some(w) = word(i) {
        return format!("`{w}`");
    }
    if let Ok((_, n)) = number_text(i) {
        return format!("number `{n}`");
    }
    let c = i.chars().next().unwrap_or(' ');
    format!("`{c}`")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_and_prefix_letters() {
        assert_eq!(word("at_blue & x"), Some("at_blue"));
        assert_eq!(word("a.b_1 "), Some("a.b_1"));
        assert_eq!(word("1abc"), None);
        assert!(starts_with_prefix_letter("XFat_blue"));
        assert!(starts_with_prefix_letter("G"));
        assert!(!starts_with_prefix_letter("X0"));
        assert!(!starts_with_prefix_letter("aUb"));
    }

    #[test]
    fn bare_names() {
        for ok in ["a", "p0", "aUb", "X0", "at_blue", "S", "min", "a.b"] {
            assert!(is_bare_name(ok), "{ok}");
        }
        for bad in [
            "", "F", "Fa", "U", "true", "TRUE", "xor", "always", "a b", "0a", "let", "é",
        ] {
            assert!(!is_bare_name(bad), "{bad}");
        }
    }

    #[test]
    fn trivia_and_numbers() {
        assert_eq!(skip_trivia("  // c\n # d\n x"), Ok("x"));
        assert_eq!(skip_trivia("/* a /* b */ c */y"), Ok("y"));
        assert!(skip_trivia("/* open").is_err());
        assert_eq!(number_text("1.5e-3x").ok().map(|r| r.1), Some("1.5e-3"));
        assert_eq!(number_text("2..5").ok().map(|r| r.1), Some("2"));
        assert_eq!(number_text("3e").ok().map(|r| r.1), Some("3"));
    }

    #[test]
    fn quoting_round_trips() {
        let q = quote("a \"b\" \\ c");
        let (rest, body) = quoted_body(&q[1..]).unwrap();
        assert_eq!(rest, "");
        assert_eq!(body, "a \"b\" \\ c");
    }
}
