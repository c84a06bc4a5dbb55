//! The compiler's diagnostics: one type for every error and warning about a spec.
//!
//! A [`Diagnostic`] has a severity, an optional code, a message, one primary
//! [`Label`] (the place the problem is), any number of secondary labels (related
//! places) and hints. Every stage of the compiler reports through it; only
//! [`render`] knows how to draw it (with `codespan-reporting`).

pub mod codes;
pub mod render;

use crate::syntax::span::Span;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// A span of the source with a short message.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

impl Label {
    pub fn new(span: Span, message: impl Into<String>) -> Label {
        Label {
            span,
            message: message.into(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub code: Option<&'static str>,
    pub message: String,
    pub primary: Option<Label>,
    pub secondary: Vec<Label>,
    pub hints: Vec<String>,
}

impl Diagnostic {
    pub fn error(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code: None,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            hints: Vec::new(),
        }
    }

    pub fn warning(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(message)
        }
    }

    pub fn with_code(mut self, code: &'static str) -> Diagnostic {
        self.code = Some(code);
        self
    }

    pub fn with_primary(mut self, label: Label) -> Diagnostic {
        self.primary = Some(label);
        self
    }

    pub fn with_secondary(mut self, label: Label) -> Diagnostic {
        self.secondary.push(label);
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hints.push(hint.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A list of diagnostics is what a failed stage returns.
pub type Diagnostics = Vec<Diagnostic>;

/// The closest candidate to `name`, if it is close enough to be a plausible typo
/// (distance at most a third of the longer length, and at least one edit kept).
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    let n = name.chars().count();
    for c in candidates {
        let m = c.chars().count();
        let limit = n.max(m).div_ceil(3).max(1);
        // The distance is at least the difference in length: skip the
        // quadratic count when that alone rules `c` out (a 20 MB name).
        if n.abs_diff(m) > limit {
            continue;
        }
        let d = strsim::levenshtein(name, c);
        if d <= limit && best.is_none_or(|(bd, bc)| d < bd || (d == bd && c < bc)) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_pick_the_closest_plausible_name() {
        let labels = ["switch_on", "switch_off", "drawer_open"];
        assert_eq!(did_you_mean("swich_off", labels), Some("switch_off"));
        assert_eq!(did_you_mean("drawer_opn", labels), Some("drawer_open"));
        assert_eq!(did_you_mean("banana", labels), None);
    }
}
