//! The spec parser, written with `nom`; one method per production of
//! `grammar/hint2.ebnf`, in the same order.
//!
//! Error strategy: a production that recognizes nothing returns a soft
//! `nom::Err::Error` (so alternatives can be tried; the furthest failure wins).
//! Once a production has seen enough to be sure what it is parsing (an operator,
//! an opening bracket, a comparison), failures are committed `nom::Err::Failure`s
//! carrying a [`SyntaxError`] with the exact span. The one deliberate backtrack is
//! at an operand: `( … )` may be a parenthesized arithmetic expression or a
//! parenthesized formula, so a predicate is tried first and a failed
//! parenthesized expression is retried as a formula.
//!
//! Cost: linear in the input, except that each operand may be scanned twice
//! (predicate attempt, then formula), so nested parentheses cost O(n·depth).
//! Recursion is bounded by [`MAX_DEPTH`].

use std::cell::Cell;

use nom::Parser as _;
use nom::branch::alt;
use nom::bytes::complete::tag;
use nom::combinator::value;

use super::ast::*;
use super::error::{PErr, Side, SyntaxError, SyntaxErrorKind as K};
use super::lexer::{self, Res};
use super::span::Span;

/// Deepest nesting of operators and brackets the parser accepts.
pub const MAX_DEPTH: usize = 200;

/// Longest name (a label, a signal, a definition), in bytes; the same limit
/// as the env file's ([`crate::env::MAX_NAME`]).
pub const MAX_NAME: usize = crate::env::MAX_NAME;

/// Largest step count in a bound or `X[n]`.
pub const MAX_STEPS: u32 = 4096;

/// Largest vector index `s[i]`.
pub const MAX_INDEX: u32 = 65535;

pub(crate) struct Parser<'s> {
    src: &'s str,
    depth: Cell<usize>,
}

struct DepthGuard<'p>(&'p Cell<usize>);

impl Drop for DepthGuard<'_> {
    fn drop(&mut self) {
        self.0.set(self.0.get() - 1);
    }
}

type Fail = nom::Err<PErr>;

impl<'s> Parser<'s> {
    pub(crate) fn new(src: &'s str) -> Parser<'s> {
        Parser {
            src,
            depth: Cell::new(0),
        }
    }

    // ---- helpers -----------------------------------------------------------

    fn off(&self, rest: &str) -> usize {
        self.src.len() - rest.len()
    }

    fn span(&self, from: &str, to: &str) -> Span {
        Span::new(self.off(from), self.off(to))
    }

    /// The span of the next `len` bytes of `i`.
    fn span_len(&self, i: &str, len: usize) -> Span {
        let o = self.off(i);
        Span::new(o, o + len)
    }

    fn hard(&self, kind: K, span: Span) -> Fail {
        nom::Err::Failure(PErr::Syntax(SyntaxError::new(kind, span)))
    }

    fn soft(&self, i: &str, expected: &'static str) -> Fail {
        nom::Err::Error(PErr::Expected {
            remaining: i.len(),
            expected,
        })
    }

    /// Skips whitespace and comments.
    fn ws<'a>(&self, i: &'a str) -> Result<&'a str, Fail> {
        lexer::skip_trivia(i).map_err(|open| {
            self.hard(
                K::Unclosed {
                    open: "/*",
                    found: "end of input".into(),
                    at: Span::point(self.src.len()),
                },
                self.span_len(open, 2),
            )
        })
    }

    fn enter(&self, i: &str) -> Result<DepthGuard<'_>, Fail> {
        let d = self.depth.get() + 1;
        if d > MAX_DEPTH {
            return Err(self.hard(K::TooDeep { limit: MAX_DEPTH }, self.span_len(i, 1)));
        }
        self.depth.set(d);
        Ok(DepthGuard(&self.depth))
    }

    /// Is `e` a soft failure at `i` itself (nothing recognized)?
    fn nothing_at(&self, e: &Fail, i: &str) -> bool {
        let here = lexer::skip_trivia(i).map_or(i.len(), str::len);
        matches!(e, nom::Err::Error(PErr::Expected { remaining, .. }) if *remaining >= here)
    }

    /// The operator token starting at `i` (for "missing left operand" messages).
    fn binary_token_at(&self, i: &str) -> Option<String> {
        if let Ok((rest, _)) = self.binary_symbol(i) {
            return Some(i[..i.len() - rest.len()].to_string());
        }
        let w = lexer::word(i)?;
        if lexer::BINARY_WORDS.contains(&w)
            || (w.len() == 1 && w.starts_with(lexer::BINARY_LETTERS))
        {
            Some(w.to_string())
        } else {
            None
        }
    }

    /// Turns "nothing here" after an operator into "operator is missing an operand".
    fn operand_of<'a, T>(
        &self,
        r: Res<'a, T>,
        at: &'a str,
        op: &str,
        op_span: Span,
        side: Side,
    ) -> Res<'a, T> {
        match r {
            Err(e) if self.nothing_at(&e, at) => Err(self.hard(
                K::MissingOperand {
                    op: op.to_string(),
                    side,
                },
                op_span,
            )),
            other => other,
        }
    }

    /// An error for "a formula was expected at `i`, and nothing matched".
    fn no_formula_here(&self, i: &str) -> Fail {
        let i = lexer::skip_trivia(i).unwrap_or(i);
        if let Some(op) = self.binary_token_at(i) {
            let span = self.span_len(i, op.len());
            return self.hard(
                K::MissingOperand {
                    op,
                    side: Side::Left,
                },
                span,
            );
        }
        self.hard(
            K::Unexpected {
                found: lexer::describe(i),
                expected: "a formula",
            },
            self.span_len(i, lexer::describe_len(i)),
        )
    }

    // ---- spec := { definition } formula [";"] ------------------------------

    pub(crate) fn spec(&self) -> Result<Spec, SyntaxError> {
        self.spec_inner().map_err(|e| self.to_syntax_error(e))
    }

    fn to_syntax_error(&self, e: Fail) -> SyntaxError {
        match e {
            nom::Err::Failure(PErr::Syntax(s)) | nom::Err::Error(PErr::Syntax(s)) => s,
            nom::Err::Failure(PErr::Expected {
                remaining,
                expected,
            })
            | nom::Err::Error(PErr::Expected {
                remaining,
                expected,
            }) => {
                let at = &self.src[self.src.len() - remaining.min(self.src.len())..];
                SyntaxError::new(
                    K::Unexpected {
                        found: lexer::describe(at),
                        expected,
                    },
                    self.span_len(at, lexer::describe_len(at)),
                )
            }
            nom::Err::Incomplete(_) => SyntaxError::new(
                K::Unexpected {
                    found: "end of input".into(),
                    expected: "more input",
                },
                Span::point(self.src.len()),
            ),
        }
    }

    fn spec_inner(&self) -> Result<Spec, Fail> {
        let mut i = self.ws(self.src)?;
        let mut defs = Vec::new();
        while lexer::word(i) == Some("let") {
            let (rest, d) = self.definition(i)?;
            defs.push(d);
            i = self.ws(rest)?;
        }
        if i.is_empty() {
            let kind = match defs.last() {
                None => K::EmptySpec,
                Some(d) => K::NoFormula { last_def: d.span },
            };
            return Err(self.hard(kind, Span::point(self.src.len())));
        }
        let formula = match self.formula(i) {
            Ok((rest, f)) => {
                i = rest;
                f
            }
            Err(e) if self.nothing_at(&e, i) => {
                if i.starts_with(')') {
                    return Err(self.hard(K::UnmatchedClose { close: ')' }, self.span_len(i, 1)));
                }
                return Err(self.no_formula_here(i));
            }
            Err(e) => return Err(e),
        };
        let mut after = self.ws(i)?;
        let mut separated = after.len() != i.len() && i[..i.len() - after.len()].contains('\n');
        if let Some(rest) = after.strip_prefix(';') {
            after = self.ws(rest)?;
            separated = true;
        }
        if after.is_empty() {
            return Ok(Spec { defs, formula });
        }
        Err(self.trailing(after, &formula, separated))
    }

    /// What to say about input left after the formula.
    fn trailing(&self, i: &str, first: &Formula, separated: bool) -> Fail {
        if lexer::word(i) == Some("let") {
            let end = self
                .definition(i)
                .map_or(self.off(i) + 3, |(rest, _)| self.off(rest));
            return self.hard(
                K::DefinitionAfterFormula {
                    formula: first.span,
                },
                Span::new(self.off(i), end),
            );
        }
        if let Some(c @ (')' | ']')) = i.chars().next() {
            return self.hard(K::UnmatchedClose { close: c }, self.span_len(i, 1));
        }
        if separated && let Ok((_, second)) = self.formula(i) {
            return self.hard(K::TwoFormulas { first: first.span }, second.span);
        }
        self.hard(
            K::Unexpected {
                found: lexer::describe(i),
                expected: "an operator or the end of the formula",
            },
            self.span_len(i, lexer::describe_len(i)),
        )
    }

    // ---- definition := "let" name "=" (expr | formula) ";" -----------------

    fn definition<'a>(&self, i: &'a str) -> Res<'a, Def> {
        let start = i;
        let after_let = self.ws(&i[3..])?;
        let (rest, name) = self.def_name(after_let)?;
        let rest = self.ws(rest)?;
        let Some(rest) = rest
            .strip_prefix('=')
            .filter(|r| !r.starts_with(['=', '>']))
        else {
            return Err(self.hard(
                K::Unexpected {
                    found: lexer::describe(rest),
                    expected: "`=` after the defined name",
                },
                self.span_len(rest, lexer::describe_len(rest)),
            ));
        };
        let rest = self.ws(rest)?;
        // An arithmetic expression directly followed by `;` is an expression
        // definition; anything else is a formula (a predicate is a formula).
        let as_expr = match self.expr(rest) {
            Ok((r, e)) if is_arithmetic(&e) && self.ws(r)?.starts_with(';') => Some((r, e)),
            Ok(_) => None,
            Err(e) if self.nothing_at(&e, rest) => None,
            Err(nom::Err::Failure(f)) => return Err(nom::Err::Failure(f)),
            Err(_) => None,
        };
        let (rest, value) = match as_expr {
            Some((r, e)) => (r, DefValue::Expr(e)),
            None => match self.formula(rest) {
                Ok((r, f)) => (r, DefValue::Formula(f)),
                Err(e) if self.nothing_at(&e, rest) => {
                    return Err(self.hard(
                        K::Unexpected {
                            found: lexer::describe(rest),
                            expected: "a formula or an expression after `=`",
                        },
                        self.span_len(rest, lexer::describe_len(rest)),
                    ));
                }
                Err(e) => return Err(e),
            },
        };
        let before_semi = rest;
        let rest = self.ws(rest)?;
        let Some(rest) = rest.strip_prefix(';') else {
            return Err(self.hard(K::MissingSemicolon, Span::point(self.off(before_semi))));
        };
        Ok((
            rest,
            Def {
                name,
                value,
                span: self.span(start, rest),
            },
        ))
    }

    fn def_name<'a>(&self, i: &'a str) -> Res<'a, Ident> {
        if let Some(body) = i.strip_prefix('"') {
            let (rest, name) = self.quoted(i, body)?;
            return Ok((
                rest,
                Ident {
                    name,
                    span: self.span(i, rest),
                },
            ));
        }
        if let Some(w) = lexer::word(i) {
            self.check_name_len(i, w.len())?;
        }
        match lexer::word(i) {
            Some(w) if lexer::is_bare_name(w) => Ok((
                &i[w.len()..],
                Ident {
                    name: w.to_string(),
                    span: self.span_len(i, w.len()),
                },
            )),
            Some(w) if lexer::is_keyword(w) || w.len() == 1 => Err(self.hard(
                K::KeywordAsName { word: w.into() },
                self.span_len(i, w.len()),
            )),
            Some(w) => Err(self.hard(
                K::Unexpected {
                    found: format!("`{w}`, which reads as an operator applied to a name"),
                    expected: "a name (quote it, or avoid starting it with F, G or X)",
                },
                self.span_len(i, w.len()),
            )),
            None => Err(self.hard(
                K::Unexpected {
                    found: lexer::describe(i),
                    expected: "a name after `let`",
                },
                self.span_len(i, lexer::describe_len(i)),
            )),
        }
    }

    /// Refuses a name (at `i`, `len` bytes long) longer than [`MAX_NAME`].
    fn check_name_len(&self, i: &str, len: usize) -> Result<(), Fail> {
        if len > MAX_NAME {
            return Err(self.hard(
                K::NameTooLong {
                    len,
                    limit: MAX_NAME,
                },
                self.span_len(i, len),
            ));
        }
        Ok(())
    }

    /// After an opening `"` (at `open`), the quoted text.
    fn quoted<'a>(&self, open: &'a str, body: &'a str) -> Res<'a, String> {
        match lexer::quoted_body(body) {
            Ok((rest, s)) => {
                self.check_name_len(open, open.len() - rest.len())?;
                Ok((rest, s))
            }
            Err(()) => Err(self.hard(
                K::Unclosed {
                    open: "\"",
                    found: "end of input".into(),
                    at: Span::point(self.src.len()),
                },
                self.span_len(open, 1),
            )),
        }
    }

    // ---- formula := implication --------------------------------------------

    pub(crate) fn formula<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let _g = self.enter(i)?;
        self.implication(i)
    }

    /// implication := disjunction [ ("->" | "<->") implication ]   (right-assoc.)
    fn implication<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let _g = self.enter(i)?;
        let (rest, lhs) = self.disjunction(i)?;
        let r = self.ws(rest)?;
        let op = alt((
            value(
                BinaryOp::Implies,
                alt((tag("-->"), tag("->"), tag("=>"), tag("→"))),
            ),
            value(
                BinaryOp::Iff,
                alt((tag("<-->"), tag("<->"), tag("<=>"), tag("↔"))),
            ),
            value(BinaryOp::Implies, word_tag("implies")),
            value(BinaryOp::Iff, word_tag("iff")),
        ))
        .parse(r);
        match op {
            Ok((after, op)) => {
                let op_span = self.span(r, after);
                let res = self.implication(after);
                let (rest, rhs) = self.operand_of(
                    res,
                    after,
                    &r[..r.len() - after.len()],
                    op_span,
                    Side::Right,
                )?;
                Ok((rest, binary(op, None, lhs, rhs)))
            }
            Err(_) => Ok((rest, lhs)),
        }
    }

    /// disjunction := exclusive { "|" exclusive }
    fn disjunction<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        self.left_chain(
            i,
            BinaryOp::Or,
            |p, i| p.exclusive(i),
            |i| alt((tag("||"), tag("|"), tag("\\/"), tag("∨"), word_tag("or"))).parse(i),
        )
    }

    /// exclusive := conjunction { "xor" conjunction }
    fn exclusive<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        self.left_chain(
            i,
            BinaryOp::Xor,
            |p, i| p.conjunction(i),
            |i| alt((tag("^"), tag("⊕"), word_tag("xor"))).parse(i),
        )
    }

    /// conjunction := temporal { "&" temporal }
    fn conjunction<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        self.left_chain(
            i,
            BinaryOp::And,
            |p, i| p.temporal(i),
            |i| alt((tag("&&"), tag("&"), tag("/\\"), tag("∧"), word_tag("and"))).parse(i),
        )
    }

    fn left_chain<'a>(
        &self,
        i: &'a str,
        op: BinaryOp,
        next: impl Fn(&Self, &'a str) -> Res<'a, Formula>,
        token: impl Fn(&'a str) -> Res<'a, &'a str>,
    ) -> Res<'a, Formula> {
        let (mut rest, first) = next(self, i)?;
        let mut operands = vec![first];
        loop {
            let r = self.ws(rest)?;
            let Ok((after, tok)) = token(r) else {
                break;
            };
            let op_span = self.span(r, after);
            let res = next(self, after);
            let (r2, rhs) = self.operand_of(res, after, tok, op_span, Side::Right)?;
            operands.push(rhs);
            rest = r2;
        }
        if operands.len() == 1 {
            return Ok((rest, operands.pop().expect("one operand")));
        }
        let span = operands[0].span.to(operands[operands.len() - 1].span);
        Ok((
            rest,
            Formula {
                kind: FormulaKind::Chain { op, operands },
                span,
            },
        ))
    }

    /// temporal := unary [ ("U" [bound] | "R" | "W" | "M") temporal ]   (right-assoc.)
    fn temporal<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let (rest, lhs) = self.unary(i)?;
        let r = self.ws(rest)?;
        let Some((after, op)) = self.temporal_op(r) else {
            return Ok((rest, lhs));
        };
        let (after, bound) = if op == BinaryOp::Until {
            self.bound(after)?
        } else {
            (after, None)
        };
        let op_span = self.span(r, after);
        let _g = self.enter(after)?;
        let res = self.temporal(after);
        let (rest, rhs) = self.operand_of(res, after, op.symbol(), op_span, Side::Right)?;
        Ok((rest, binary(op, bound, lhs, rhs)))
    }

    fn temporal_op<'a>(&self, i: &'a str) -> Option<(&'a str, BinaryOp)> {
        let w = lexer::word(i)?;
        let by_word = match w {
            "until" => Some(BinaryOp::Until),
            "release" => Some(BinaryOp::Release),
            "unless" => Some(BinaryOp::WeakUntil),
            _ => None,
        };
        if let Some(op) = by_word {
            return Some((&i[w.len()..], op));
        }
        // After an operand, a letter operator may be glued to what follows.
        let op = match i.as_bytes()[0] {
            b'U' => BinaryOp::Until,
            b'R' | b'V' => BinaryOp::Release,
            b'W' => BinaryOp::WeakUntil,
            b'M' => BinaryOp::StrongRelease,
            _ => return None,
        };
        Some((&i[1..], op))
    }

    /// Any binary operator symbol (used to explain a missing left operand).
    fn binary_symbol<'a>(&self, i: &'a str) -> Res<'a, &'a str> {
        alt((
            alt((
                tag("-->"),
                tag("->"),
                tag("=>"),
                tag("<-->"),
                tag("<->"),
                tag("<=>"),
            )),
            alt((
                tag("||"),
                tag("|"),
                tag("\\/"),
                tag("&&"),
                tag("&"),
                tag("/\\"),
                tag("^"),
            )),
            alt((tag("→"), tag("↔"), tag("∨"), tag("∧"), tag("⊕"))),
        ))
        .parse(i)
    }

    // ---- unary := prefix unary | atom ----------------------------------------

    fn unary<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let _g = self.enter(i)?;
        let i = self.ws(i)?;
        if let Some((after, op, name)) = self.prefix_op(i) {
            let (after, bound) = match op {
                UnaryOp::Not => (after, None),
                _ => self.bound(after)?,
            };
            if op == UnaryOp::Next
                && let Some(b) = bound
                && b.hi != Some(b.lo)
            {
                return Err(self.hard(K::NextRange, b.span));
            }
            let op_span = self.span(i, after);
            let res = self.unary(after);
            let (rest, arg) = self.operand_of(res, after, name, op_span, Side::Only)?;
            let span = op_span.to(arg.span);
            return Ok((
                rest,
                Formula {
                    kind: FormulaKind::Unary {
                        op,
                        bound,
                        arg: Box::new(arg),
                    },
                    span,
                },
            ));
        }
        self.atom(i)
    }

    /// A prefix operator at `i`: `!`, `~`, `not`, `X`, `next`, `F`, `<>`, `eventually`,
    /// `G`, `[]`, `always` (and `¬ ○ ◇ □`).
    fn prefix_op<'a>(&self, i: &'a str) -> Option<(&'a str, UnaryOp, &'static str)> {
        let sym: Res<'a, (UnaryOp, &'static str)> = alt((
            value((UnaryOp::Not, "!"), alt((tag("!"), tag("~"), tag("¬")))),
            value((UnaryOp::Finally, "<>"), alt((tag("<>"), tag("◇")))),
            value((UnaryOp::Globally, "[]"), alt((tag("[]"), tag("□")))),
            value((UnaryOp::Next, "X"), tag("○")),
        ))
        .parse(i);
        if let Ok((rest, (op, name))) = sym {
            // `!=` is an (unsupported) comparison, not a negation.
            if !(op == UnaryOp::Not && rest.starts_with('=')) {
                return Some((rest, op, name));
            }
        }
        let w = lexer::word(i)?;
        let by_word = match w {
            "not" => Some((UnaryOp::Not, "not")),
            "next" => Some((UnaryOp::Next, "next")),
            "eventually" => Some((UnaryOp::Finally, "eventually")),
            "always" => Some((UnaryOp::Globally, "always")),
            _ => None,
        };
        if let Some((op, name)) = by_word {
            return Some((&i[w.len()..], op, name));
        }
        if lexer::is_bool_word(w).is_none() && lexer::starts_with_prefix_letter(w) {
            let (op, name) = match w.as_bytes()[0] {
                b'F' => (UnaryOp::Finally, "F"),
                b'G' => (UnaryOp::Globally, "G"),
                _ => (UnaryOp::Next, "X"),
            };
            return Some((&i[1..], op, name));
        }
        None
    }

    // ---- bound := "[" steps [ sep [ steps | "inf" | "$" ] ] "]" -------------

    fn bound<'a>(&self, i: &'a str) -> Res<'a, Option<Bound>> {
        let j = lexer::blanks(i)?.0;
        let Some(inner) = j.strip_prefix('[') else {
            return Ok((i, None));
        };
        if lexer::blanks(inner)?.0.starts_with(']') {
            // `F[]` is `F G` (Spot): `[]` is the box operator, not a bound.
            return Ok((i, None));
        }
        let (r, lo) = self.steps(lexer::blanks(inner)?.0)?;
        let r = lexer::blanks(r)?.0;
        let sep: Res<'a, &str> = alt((tag(","), tag(".."), tag(":"))).parse(r);
        let (r, hi) = match sep {
            Ok((r, _)) => {
                let r = lexer::blanks(r)?.0;
                if let Ok((r2, _)) = alt((word_tag("inf"), tag("$"))).parse(r) {
                    (r2, None)
                } else if r.starts_with(']') {
                    (r, None)
                } else {
                    let (r2, hi) = self.steps(r)?;
                    (r2, Some(hi))
                }
            }
            Err(_) => (r, Some(lo)),
        };
        let r = lexer::blanks(r)?.0;
        let Some(rest) = r.strip_prefix(']') else {
            return Err(self.hard(
                K::Unclosed {
                    open: "[",
                    found: lexer::describe(r),
                    at: self.span_len(r, lexer::describe_len(r)),
                },
                self.span_len(j, 1),
            ));
        };
        let span = self.span(j, rest);
        if let Some(hi) = hi
            && lo > hi
        {
            return Err(self.hard(K::EmptyInterval { lo, hi }, span));
        }
        Ok((rest, Some(Bound { lo, hi, span })))
    }

    /// A step count: a non-negative integer no larger than [`MAX_STEPS`].
    fn steps<'a>(&self, i: &'a str) -> Res<'a, u32> {
        self.small_uint(i, MAX_STEPS, "a step count (a whole number)")
    }

    fn small_uint<'a>(&self, i: &'a str, max: u32, what: &'static str) -> Res<'a, u32> {
        if let Some(r) = i.strip_prefix('-') {
            let len = 1 + lexer::number_text(r).map_or(0, |(_, t)| t.len());
            return Err(self.hard(K::NegativeBound, self.span_len(i, len)));
        }
        let (rest, text) = match lexer::number_text(i) {
            Ok(x) => x,
            Err(_) => {
                return Err(self.hard(
                    K::Unexpected {
                        found: lexer::describe(i),
                        expected: what,
                    },
                    self.span_len(i, lexer::describe_len(i)),
                ));
            }
        };
        let span = self.span_len(i, text.len());
        if !text.bytes().all(|b| b.is_ascii_digit()) {
            return Err(self.hard(K::FractionalBound, span));
        }
        match text.parse::<u64>() {
            Ok(v) if v <= u64::from(max) => Ok((rest, v as u32)),
            _ => Err(self.hard(
                K::NumberTooLarge {
                    text: text.to_string(),
                    max: max.to_string(),
                },
                span,
            )),
        }
    }

    // ---- atom := predicate | bool | name | string | "(" formula ")" ----------

    fn atom<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let pred_err = match self.predicate(i) {
            Ok(x) => return Ok(x),
            Err(nom::Err::Error(e)) => e,
            Err(e) => return Err(e),
        };
        // Constants: `true`/`false` in any case, `1`/`0` alone.
        if let Some(w) = lexer::word(i)
            && let Some(b) = lexer::is_bool_word(w)
        {
            return Ok((&i[w.len()..], bool_formula(b, self.span_len(i, w.len()))));
        }
        if let Some(c @ ('0' | '1')) = i.chars().next()
            && !i[1..].starts_with(|c: char| lexer::is_word_char(c))
        {
            return Ok((&i[1..], bool_formula(c == '1', self.span_len(i, 1))));
        }
        if let Some(body) = i.strip_prefix('"') {
            let (rest, name) = self.quoted(i, body)?;
            return Ok((
                rest,
                Formula {
                    kind: FormulaKind::Atom(name),
                    span: self.span(i, rest),
                },
            ));
        }
        if let Some(inner) = i.strip_prefix('(') {
            return self.paren_formula(i, inner);
        }
        if let Some(w) = lexer::word(i) {
            if lexer::is_keyword(w) {
                if lexer::BINARY_WORDS.contains(&w) {
                    return Err(self.no_formula_here(i));
                }
                return Err(self.hard(
                    K::KeywordAsName { word: w.into() },
                    self.span_len(i, w.len()),
                ));
            }
            if w.len() == 1 && w.starts_with(lexer::BINARY_LETTERS) {
                return Err(self.no_formula_here(i));
            }
            self.check_name_len(i, w.len())?;
            return Ok((
                &i[w.len()..],
                Formula {
                    kind: FormulaKind::Atom(w.to_string()),
                    span: self.span_len(i, w.len()),
                },
            ));
        }
        let here = PErr::Expected {
            remaining: i.len(),
            expected: "a formula",
        };
        Err(nom::Err::Error(nom::error::ParseError::<&str>::or(
            pred_err, here,
        )))
    }

    fn paren_formula<'a>(&self, open: &'a str, inner: &'a str) -> Res<'a, Formula> {
        let (rest, mut f) = match self.formula(inner) {
            Ok(x) => x,
            Err(e) if self.nothing_at(&e, inner) => {
                let at = self.ws(inner)?;
                if at.is_empty() {
                    return Err(self.unclosed_paren(open, at));
                }
                return Err(self.no_formula_here(at));
            }
            Err(e) => return Err(e),
        };
        let r = self.ws(rest)?;
        let Some(rest) = r.strip_prefix(')') else {
            return Err(self.unclosed_paren(open, r));
        };
        f.span = self.span(open, rest);
        Ok((rest, f))
    }

    fn unclosed_paren(&self, open: &str, at: &str) -> Fail {
        self.hard(
            K::Unclosed {
                open: "(",
                found: lexer::describe(at),
                at: self.span_len(at, lexer::describe_len(at)),
            },
            self.span_len(open, 1),
        )
    }

    // ---- predicate := expr cmp expr ------------------------------------------

    fn predicate<'a>(&self, i: &'a str) -> Res<'a, Formula> {
        let (rest, lhs) = self.expr(i)?;
        let r = self.ws(rest)?;
        let cmp: Res<'a, Cmp> = alt((
            value(Cmp::Le, tag("<=")),
            value(Cmp::Ge, tag(">=")),
            value(Cmp::Lt, tag("<")),
            value(Cmp::Gt, tag(">")),
        ))
        .parse(r);
        let is_iff = r.starts_with("<->") || r.starts_with("<-->") || r.starts_with("<=>");
        match cmp {
            Ok((after, cmp)) if !is_iff && !r.starts_with("<>") => {
                let op_span = self.span(r, after);
                let res = self.expr(after);
                let (rest, rhs) =
                    self.operand_of(res, after, cmp.symbol(), op_span, Side::Right)?;
                let span = lhs.span.to(rhs.span);
                Ok((
                    rest,
                    Formula {
                        kind: FormulaKind::Pred(Box::new(Predicate { lhs, cmp, rhs })),
                        span,
                    },
                ))
            }
            _ => {
                if let Ok((_, op)) = alt((tag::<_, _, PErr>("=="), tag("!="), tag("!=="))).parse(r)
                {
                    return Err(
                        self.hard(K::Equality { op: op.into() }, self.span_len(r, op.len()))
                    );
                }
                if r.starts_with('=') && !r.starts_with("=>") {
                    return Err(self.hard(K::Equality { op: "=".into() }, self.span_len(r, 1)));
                }
                if let ExprKind::Num(_) = lhs.kind
                    && is_arithmetic(&lhs)
                {
                    let text = self.src[lhs.span.range()].to_string();
                    return Err(self.hard(K::NumberAsFormula { text }, lhs.span));
                }
                if is_arithmetic(&lhs) {
                    return Err(self.hard(K::ExpectedComparison, lhs.span));
                }
                Err(self.soft(r, "a comparison"))
            }
        }
    }

    // ---- expr := term { ("+" | "-") term } -----------------------------------

    pub(crate) fn expr<'a>(&self, i: &'a str) -> Res<'a, Expr> {
        let _g = self.enter(i)?;
        let i = self.ws(i)?;
        let (mut rest, mut acc) = self.term(i)?;
        loop {
            let r = self.ws(rest)?;
            let op = if r.starts_with('+') {
                ArithOp::Add
            } else if r.starts_with('-') && !r.starts_with("->") && !r.starts_with("-->") {
                ArithOp::Sub
            } else {
                return Ok((rest, acc));
            };
            let after = &r[1..];
            let res = self.term(after);
            let (r2, rhs) =
                self.operand_of(res, after, op.symbol(), self.span_len(r, 1), Side::Right)?;
            let span = acc.span.to(rhs.span);
            acc = Expr {
                kind: ExprKind::Binary(op, Box::new(acc), Box::new(rhs)),
                span,
            };
            rest = r2;
        }
    }

    /// term := factor { ("*" | "/") factor }
    fn term<'a>(&self, i: &'a str) -> Res<'a, Expr> {
        let (mut rest, mut acc) = self.factor(i)?;
        loop {
            let r = self.ws(rest)?;
            let op = if r.starts_with('*') {
                ArithOp::Mul
            } else if r.starts_with('/') && !r.starts_with("/\\") {
                ArithOp::Div
            } else {
                return Ok((rest, acc));
            };
            let after = &r[1..];
            let res = self.factor(after);
            let (r2, rhs) =
                self.operand_of(res, after, op.symbol(), self.span_len(r, 1), Side::Right)?;
            let span = acc.span.to(rhs.span);
            acc = Expr {
                kind: ExprKind::Binary(op, Box::new(acc), Box::new(rhs)),
                span,
            };
            rest = r2;
        }
    }

    /// factor := "-" factor | postfix
    fn factor<'a>(&self, i: &'a str) -> Res<'a, Expr> {
        let _g = self.enter(i)?;
        let i = self.ws(i)?;
        if i.starts_with('-') && !i.starts_with("->") && !i.starts_with("-->") {
            let after = &i[1..];
            let res = self.factor(after);
            let (rest, arg) = self.operand_of(res, after, "-", self.span_len(i, 1), Side::Only)?;
            let span = self.span_len(i, 1).to(arg.span);
            return Ok((
                rest,
                Expr {
                    kind: ExprKind::Neg(Box::new(arg)),
                    span,
                },
            ));
        }
        self.postfix(i)
    }

    /// postfix := primary { "[" index "]" }
    fn postfix<'a>(&self, i: &'a str) -> Res<'a, Expr> {
        let (mut rest, mut acc) = self.primary(i)?;
        loop {
            let r = lexer::blanks(rest)?.0;
            let Some(inner) = r.strip_prefix('[') else {
                return Ok((rest, acc));
            };
            let inner = lexer::blanks(inner)?.0;
            let (after, value) = self.small_uint(inner, MAX_INDEX, "an index (a whole number)")?;
            let ispan = self.span(inner, after);
            let after = lexer::blanks(after)?.0;
            let Some(after) = after.strip_prefix(']') else {
                return Err(self.hard(
                    K::Unclosed {
                        open: "[",
                        found: lexer::describe(after),
                        at: self.span_len(after, lexer::describe_len(after)),
                    },
                    self.span_len(r, 1),
                ));
            };
            let span = acc.span.to(self.span(r, after));
            acc = Expr {
                kind: ExprKind::Index(Box::new(acc), Index { value, span: ispan }),
                span,
            };
            rest = after;
        }
    }

    /// primary := number | vector | call | name | "(" expr ")"
    fn primary<'a>(&self, i: &'a str) -> Res<'a, Expr> {
        if let Ok((rest, text)) = lexer::number_text(i) {
            let span = self.span(i, rest);
            return match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok((
                    rest,
                    Expr {
                        kind: ExprKind::Num(v),
                        span,
                    },
                )),
                _ => Err(self.hard(
                    K::NumberTooLarge {
                        text: text.into(),
                        max: format!("{:e}", f64::MAX),
                    },
                    span,
                )),
            };
        }
        if let Some(inner) = i.strip_prefix('[') {
            if lexer::blanks(inner)?.0.starts_with(']') {
                return Err(self.soft(i, "an expression"));
            }
            let (rest, items) = self.list(i, inner, ']')?;
            return Ok((
                rest,
                Expr {
                    kind: ExprKind::Vector(items),
                    span: self.span(i, rest),
                },
            ));
        }
        if let Some(inner) = i.strip_prefix('(') {
            // A parenthesized expression, or (on any failure) not an expression at
            // all: the caller then retries `(` as a parenthesized formula.
            let Ok((rest, mut e)) = self.expr(inner) else {
                return Err(self.soft(i, "an expression"));
            };
            let Ok(r) = self.ws(rest) else {
                return Err(self.soft(i, "an expression"));
            };
            let Some(rest) = r.strip_prefix(')') else {
                return Err(self.soft(i, "an expression"));
            };
            e.span = self.span(i, rest);
            return Ok((rest, e));
        }
        let Some(w) = lexer::word(i) else {
            return Err(self.soft(i, "an expression"));
        };
        if lexer::is_keyword(w) || lexer::starts_with_prefix_letter(w) {
            return Err(self.soft(i, "an expression"));
        }
        let after = &i[w.len()..];
        if let Some(inner) = after.strip_prefix('(') {
            let Some(func) = Func::from_name(w) else {
                let suggestion = crate::diagnostic::did_you_mean(w, Func::ALL.map(Func::name))
                    .and_then(|s| Func::from_name(s).map(Func::name));
                return Err(self.hard(
                    K::UnknownFunction {
                        name: w.to_string(),
                        suggestion,
                    },
                    self.span_len(i, w.len()),
                ));
            };
            let (rest, args) = self.list(after, inner, ')')?;
            let span = self.span(i, rest);
            let (lo, hi) = func.arity();
            if args.len() < lo || hi.is_some_and(|h| args.len() > h) {
                let expected = match (lo, hi) {
                    (1, Some(1)) => "one argument".to_string(),
                    (2, Some(2)) => "two arguments".to_string(),
                    (n, None) => format!("at least {n} arguments"),
                    (a, Some(b)) => format!("{a} to {b} arguments"),
                };
                return Err(self.hard(
                    K::Arity {
                        func: func.name(),
                        expected,
                        found: args.len(),
                    },
                    span,
                ));
            }
            return Ok((
                rest,
                Expr {
                    kind: ExprKind::Call(func, args),
                    span,
                },
            ));
        }
        self.check_name_len(i, w.len())?;
        Ok((
            after,
            Expr {
                kind: ExprKind::Name(w.to_string()),
                span: self.span_len(i, w.len()),
            },
        ))
    }

    /// `expr { "," expr } close`, after the opener at `open` (committed).
    fn list<'a>(&self, open: &'a str, inner: &'a str, close: char) -> Res<'a, Vec<Expr>> {
        let mut items = Vec::new();
        let mut r = self.ws(inner)?;
        if let Some(rest) = r.strip_prefix(close) {
            return Ok((rest, items));
        }
        loop {
            let (rest, e) = match self.expr(r) {
                Ok(x) => x,
                Err(e) if self.nothing_at(&e, r) => {
                    let at = self.ws(r)?;
                    if at.is_empty() {
                        return Err(self.unclosed(open, close, at));
                    }
                    return Err(self.hard(
                        K::Unexpected {
                            found: lexer::describe(at),
                            expected: "an expression",
                        },
                        self.span_len(at, lexer::describe_len(at)),
                    ));
                }
                Err(e) => return Err(e),
            };
            items.push(e);
            let rest = self.ws(rest)?;
            if let Some(rest) = rest.strip_prefix(',') {
                r = rest;
            } else if let Some(rest) = rest.strip_prefix(close) {
                return Ok((rest, items));
            } else {
                return Err(self.unclosed(open, close, rest));
            }
        }
    }

    fn unclosed(&self, open: &str, close: char, at: &str) -> Fail {
        let open_s = if close == ']' { "[" } else { "(" };
        self.hard(
            K::Unclosed {
                open: open_s,
                found: lexer::describe(at),
                at: self.span_len(at, lexer::describe_len(at)),
            },
            self.span_len(open, 1),
        )
    }
}

/// A keyword followed by a non-word character.
fn word_tag<'a>(w: &'static str) -> impl FnMut(&'a str) -> Res<'a, &'a str> {
    move |i: &'a str| match lexer::word(i) {
        Some(x) if x == w => Ok((&i[w.len()..], &i[..w.len()])),
        _ => Err(nom::Err::Error(PErr::Expected {
            remaining: i.len(),
            expected: w,
        })),
    }
}

fn binary(op: BinaryOp, bound: Option<Bound>, lhs: Formula, rhs: Formula) -> Formula {
    let span = lhs.span.to(rhs.span);
    Formula {
        kind: FormulaKind::Binary {
            op,
            bound,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        },
        span,
    }
}

fn bool_formula(b: bool, span: Span) -> Formula {
    Formula {
        kind: FormulaKind::Bool(b),
        span,
    }
}

/// Is `e` certainly arithmetic (so cannot be read as a formula)? Bare names and the
/// literals 0 and 1 could also be formulas.
pub(crate) fn is_arithmetic(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Name(_) => false,
        ExprKind::Num(v) => *v != 0.0 && *v != 1.0,
        _ => true,
    }
}
