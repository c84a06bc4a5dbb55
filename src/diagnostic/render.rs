//! Drawing diagnostics with `codespan-reporting`: the one place that knows how.
//!
//! [`to_string`] renders without colour (tests and snapshots use it);
//! [`to_stderr`] renders with colour when stderr is a terminal.

use super::{Diagnostic, Severity};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, Config};

fn convert(d: &Diagnostic, source_len: usize) -> cs::Diagnostic<()> {
    let clamp = |r: std::ops::Range<usize>| r.start.min(source_len)..r.end.min(source_len);
    let mut labels = Vec::new();
    if let Some(p) = &d.primary {
        labels.push(cs::Label::primary((), clamp(p.span.range())).with_message(&p.message));
    }
    for s in &d.secondary {
        labels.push(cs::Label::secondary((), clamp(s.span.range())).with_message(&s.message));
    }
    let base = match d.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    let mut out = base.with_message(&d.message).with_labels(labels);
    if let Some(code) = d.code {
        out = out.with_code(code);
    }
    out.with_notes(d.hints.iter().map(|h| format!("hint: {h}")).collect())
}

/// Renders `diagnostics` about `source` (shown as `name`) as plain text.
pub fn to_string(name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    let file = SimpleFile::new(name, source);
    let config = Config::default();
    let mut out = String::new();
    for d in diagnostics {
        // Rendering into a String cannot fail for spans clamped to the source.
        if term::emit_to_string(&mut out, &config, &file, &convert(d, source.len())).is_err() {
            out.push_str(&format!("error: {}\n", d.message));
        }
    }
    out
}

/// Writes `diagnostics` to stderr, in colour when stderr is a terminal.
pub fn to_stderr(name: &str, source: &str, diagnostics: &[Diagnostic]) {
    use codespan_reporting::term::termcolor::{ColorChoice, StandardStream};
    use std::io::IsTerminal;
    let choice = if std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none() {
        ColorChoice::Auto
    } else {
        ColorChoice::Never
    };
    let mut stream = StandardStream::stderr(choice);
    let file = SimpleFile::new(name, source);
    let config = Config::default();
    let styles = term::Styles::default();
    let mut writer = term::StylesWriter::new(&mut stream, &styles);
    for d in diagnostics {
        if term::emit_to_write_style(&mut writer, &config, &file, &convert(d, source.len()))
            .is_err()
        {
            eprintln!("error: {}", d.message);
        }
    }
}
