//! Drawing diagnostics with `codespan-reporting`: the one place that knows how.
//!
//! [`to_string`] renders without colour (tests and snapshots use it);
//! [`to_stderr`] renders with colour when stderr is a terminal.
//!
//! A diagnostic never echoes megabytes: source lines longer than [`MAX_LINE`]
//! bytes are shown as windows around the labels' ends (`…` marks what is cut),
//! and messages, labels and hints are cut at [`MAX_TEXT`] bytes; past
//! [`MAX_SHOWN`] diagnostics the rest are counted, not drawn. All of it costs
//! time linear in the source.

use super::{Diagnostic, Severity};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, Config};

/// Longest source line shown whole.
pub const MAX_LINE: usize = 240;
/// Context kept on each side of a label's end in a longer line.
const CONTEXT: usize = 60;
/// Longest message, label or hint shown whole.
pub const MAX_TEXT: usize = 400;
/// Most diagnostics drawn; the rest are counted in one line.
pub const MAX_SHOWN: usize = 50;

/// The diagnostics drawn, and the line that counts the others (if any).
fn shown(diagnostics: &[Diagnostic]) -> (&[Diagnostic], Option<String>) {
    if diagnostics.len() <= MAX_SHOWN {
        return (diagnostics, None);
    }
    let rest = &diagnostics[MAX_SHOWN..];
    let errors = rest.iter().filter(|d| d.is_error()).count();
    let warnings = rest.len() - errors;
    let line = format!(
        "… and {} more ({errors} errors, {warnings} warnings) not shown\n",
        rest.len()
    );
    (&diagnostics[..MAX_SHOWN], Some(line))
}

/// `s` cut at [`MAX_TEXT`] bytes (on a character boundary), with `…` and the
/// number of bytes left out.
fn clip_text(s: &str) -> std::borrow::Cow<'_, str> {
    if s.len() <= MAX_TEXT {
        return s.into();
    }
    let cut = floor_char(s, MAX_TEXT);
    format!("{}… ({} more bytes)", &s[..cut], s.len() - cut).into()
}

fn floor_char(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The source as shown: long lines cut to windows around `points` (sorted byte
/// offsets), and a map from source offsets to offsets in the shown text.
struct Shown<'a> {
    text: std::borrow::Cow<'a, str>,
    /// Kept pieces: (source start, source end, shown start), in order.
    pieces: Vec<(usize, usize, usize)>,
}

impl Shown<'_> {
    fn new<'a>(source: &'a str, points: &[usize]) -> Shown<'a> {
        if source.lines().all(|l| l.len() <= MAX_LINE) {
            return Shown {
                text: source.into(),
                pieces: vec![(0, source.len(), 0)],
            };
        }
        let mut text = String::new();
        let mut pieces = Vec::new();
        let mut base = 0;
        for line in source.split_inclusive('\n') {
            let end = base + line.len();
            let body_end = base + line.trim_end_matches(['\n', '\r']).len();
            if body_end - base <= MAX_LINE {
                pieces.push((base, end, text.len()));
                text.push_str(line);
                base = end;
                continue;
            }
            // Windows around the points on this line (or its start), merged.
            let lo = points.partition_point(|&p| p < base);
            let hi = points.partition_point(|&p| p <= body_end);
            let mut windows: Vec<(usize, usize)> = Vec::new();
            let here: Vec<usize> = if lo == hi {
                vec![base]
            } else {
                points[lo..hi].to_vec()
            };
            for p in here {
                let a = floor_char(source, p.saturating_sub(CONTEXT).max(base));
                let b = floor_char(source, (p + CONTEXT).min(body_end));
                match windows.last_mut() {
                    Some(w) if a <= w.1 => w.1 = w.1.max(b),
                    _ => windows.push((a, b)),
                }
            }
            let mut at = base;
            for (a, b) in windows {
                if a > at {
                    text.push('…');
                }
                pieces.push((a, b, text.len()));
                text.push_str(&source[a..b]);
                at = b;
            }
            if at < body_end {
                text.push('…');
            }
            // The line ending.
            pieces.push((body_end, end, text.len()));
            text.push_str(&source[body_end..end]);
            base = end;
        }
        Shown {
            text: text.into(),
            pieces,
        }
    }

    /// Where source offset `o` is shown (the end of the piece before it, if it
    /// was cut).
    fn map(&self, o: usize) -> usize {
        let i = self.pieces.partition_point(|&(s, _, _)| s <= o);
        match i.checked_sub(1).map(|i| self.pieces[i]) {
            Some((s, e, n)) => n + o.min(e) - s,
            None => 0,
        }
    }

    fn range(&self, r: std::ops::Range<usize>) -> std::ops::Range<usize> {
        let len = self.text.len();
        self.map(r.start).min(len)..self.map(r.end).min(len)
    }
}

/// The label ends of `diagnostics`, sorted.
fn points(diagnostics: &[Diagnostic]) -> Vec<usize> {
    let mut out: Vec<usize> = diagnostics
        .iter()
        .flat_map(|d| d.primary.iter().chain(&d.secondary))
        .flat_map(|l| [l.span.start as usize, l.span.end as usize])
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

fn convert(d: &Diagnostic, shown: &Shown) -> cs::Diagnostic<()> {
    let mut labels = Vec::new();
    if let Some(p) = &d.primary {
        labels.push(
            cs::Label::primary((), shown.range(p.span.range())).with_message(clip_text(&p.message)),
        );
    }
    for s in &d.secondary {
        labels.push(
            cs::Label::secondary((), shown.range(s.span.range()))
                .with_message(clip_text(&s.message)),
        );
    }
    let base = match d.severity {
        Severity::Error => cs::Diagnostic::error(),
        Severity::Warning => cs::Diagnostic::warning(),
    };
    let mut out = base.with_message(clip_text(&d.message)).with_labels(labels);
    if let Some(code) = d.code {
        out = out.with_code(code);
    }
    out.with_notes(
        d.hints
            .iter()
            .map(|h| format!("hint: {}", clip_text(h)))
            .collect(),
    )
}

/// Renders `diagnostics` about `source` (shown as `name`) as plain text.
pub fn to_string(name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    let (diagnostics, more) = shown(diagnostics);
    let shown = Shown::new(source, &points(diagnostics));
    let file = SimpleFile::new(name, shown.text.as_ref());
    let config = Config::default();
    let mut out = String::new();
    for d in diagnostics {
        // Rendering into a String cannot fail for spans clamped to the source.
        if term::emit_to_string(&mut out, &config, &file, &convert(d, &shown)).is_err() {
            out.push_str(&format!("error: {}\n", clip_text(&d.message)));
        }
    }
    if let Some(m) = more {
        out.push_str(&m);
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
    let (diagnostics, more) = shown(diagnostics);
    let shown = Shown::new(source, &points(diagnostics));
    let file = SimpleFile::new(name, shown.text.as_ref());
    let config = Config::default();
    let styles = term::Styles::default();
    let mut writer = term::StylesWriter::new(&mut stream, &styles);
    for d in diagnostics {
        if term::emit_to_write_style(&mut writer, &config, &file, &convert(d, &shown)).is_err() {
            eprintln!("error: {}", clip_text(&d.message));
        }
    }
    if let Some(m) = more {
        eprint!("{m}");
    }
}
