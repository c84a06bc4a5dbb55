//! Name resolution and type checking: AST (+ env) to an LTL formula whose atoms
//! are labels (AP_hi) or STL predicates (AP_lo).
//!
//! Rules (`docs/spec-language.md`, "Names"):
//! - an identifier in a formula is a `let`-bound name (defined above its use), a
//!   label of the env, or an error; without an env every other identifier is a
//!   label, as in Spot;
//! - a `let` bound to one predicate defines a low-level atom of that name; a `let`
//!   bound to any other formula is a macro, expanded where it is used; a `let`
//!   bound to an arithmetic expression may only be used inside predicates;
//! - signals appear only inside predicates, labels never do;
//! - an inline predicate is a low-level atom named by its printed text;
//! - bounded operators are expanded into `X` (`F[a,b] f = X^a (f | X(f | …))`,
//!   `f U[a,b] g = G[0,a-1] f & X^a (g | (f & X(g | …)))`, as RTAMT's discrete
//!   semantics: `f` must hold strictly before the step where `g` holds).
//!
//! All errors are collected; resolution fails if there is at least one.

use std::collections::{HashMap, HashSet};

use crate::diagnostic::{Diagnostic, Label, did_you_mean};
use crate::env::Env;
use crate::ltl::{Arena, Formula};
use crate::syntax::ast::{self, BinaryOp, DefValue, ExprKind, FormulaKind, UnaryOp};
use crate::syntax::print;
use crate::syntax::span::Span;
use hint2_contract::stl::{self, ArithOp, Func, Shape};

/// What an atomic proposition of the resolved formula stands for.
#[derive(Clone, Debug, PartialEq)]
pub enum AtomKind {
    /// A high-level label; `index` is its position in the env's `labels` (or, with
    /// no env, in order of first use).
    Label { index: usize },
    /// A low-level atom: an STL predicate over the state, and its text in hint2
    /// syntax (as written, names unresolved).
    Predicate {
        predicate: stl::Predicate,
        text: String,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    pub name: String,
    pub kind: AtomKind,
}

/// The result of resolving a spec.
#[derive(Clone, Debug)]
pub struct Resolved {
    pub arena: Arena,
    pub formula: Formula,
    /// The atoms of the formula: labels in label order, then low-level atoms in
    /// order of first use.
    pub atoms: Vec<Atom>,
    /// Warnings (unused definitions).
    pub warnings: Vec<Diagnostic>,
    /// Where the spec's formula is in the source.
    pub formula_span: Span,
    /// The formula as STL (bounded operators kept), over the predicates in the
    /// order of [`Resolved::predicates`] and the labels in label order.
    pub stl: stl::robustness::Stl,
}

impl Resolved {
    pub fn labels(&self) -> impl Iterator<Item = &Atom> {
        self.atoms
            .iter()
            .filter(|a| matches!(a.kind, AtomKind::Label { .. }))
    }

    pub fn predicates(&self) -> impl Iterator<Item = &Atom> {
        self.atoms
            .iter()
            .filter(|a| matches!(a.kind, AtomKind::Predicate { .. }))
    }
}

/// Upper bound on formula nodes created by expanding bounded operators.
pub const MAX_NODES: usize = 1_000_000;

/// Resolves `spec` against `env` (or, with `None`, pure LTL over labels).
pub fn resolve(
    spec: &ast::Spec,
    env: Option<&Env>,
    source: &str,
) -> Result<Resolved, Vec<Diagnostic>> {
    let mut r = Resolver {
        env,
        source,
        defs: HashMap::new(),
        arena: Arena::new(),
        labels: Vec::new(),
        preds: Vec::new(),
        errors: Vec::new(),
        used: HashSet::new(),
        measures: HashMap::new(),
        expanded: HashMap::new(),
        limits: Vec::new(),
        work: 0,
        steps: 0,
    };
    for d in &spec.defs {
        if let Some(prev) = r.defs.get(d.name.name.as_str()) {
            r.errors.push(
                Diagnostic::error(format!("`{}` is defined twice", d.name.name))
                    .with_code("E0101")
                    .with_primary(Label::new(d.name.span, "defined again here"))
                    .with_secondary(Label::new(prev.name.span, "first defined here")),
            );
            continue;
        }
        if let Some(env) = env {
            let n = &d.name.name;
            let what = if env.label_index(n).is_some() {
                Some("a label")
            } else if env.signals.contains_key(n) {
                Some("a signal")
            } else {
                None
            };
            if let Some(what) = what {
                r.errors.push(
                    Diagnostic::error(format!("`{n}` is already {what} of the env"))
                        .with_code("E0102")
                        .with_primary(Label::new(d.name.span, "this definition would hide it"))
                        .with_hint("choose another name"),
                );
                continue;
            }
        }
        // Check the definition's own body now, so that errors in unused
        // definitions are reported too; a macro is expanded once, here.
        let name = d.name.name.as_str();
        match &d.value {
            DefValue::Expr(e) => {
                let mut m = r.measure_expr(e);
                let ok = r.within_limits(m, d.name.span, "this definition");
                m.broken |= !ok;
                r.measures.insert(name, m);
                if ok {
                    let _ = r.expr(e);
                }
            }
            DefValue::Formula(f) => {
                if let FormulaKind::Pred(p) = &f.kind {
                    let mut m = r.measure(f);
                    let ok = r.within_limits(m, d.name.span, "this definition");
                    m.broken |= !ok;
                    r.measures.insert(name, m);
                    if ok {
                        let _ = r.predicate(p);
                    }
                } else {
                    let mut m = r.measure(f);
                    let ok = r.within_limits(m, d.name.span, "this definition");
                    m.broken |= !ok;
                    r.measures.insert(name, m);
                    let before = r.steps;
                    let body = if ok { r.formula(f) } else { None };
                    // Steps count where the macro is used, once per use.
                    let steps = r.steps - before;
                    r.steps = before;
                    r.expanded.insert(name, (body, steps));
                }
            }
        }
        r.defs.insert(name, d);
    }
    let m = r.measure(&spec.formula);
    let formula = if r.within_limits(m, spec.formula.span, "this formula") {
        r.formula(&spec.formula)
    } else {
        None
    };
    r.errors.append(&mut r.limits);
    if !r.errors.is_empty() {
        return Err(r.errors);
    }
    let Some(formula) = formula else {
        return Err(vec![Diagnostic::error(
            "internal error: no formula and no error",
        )]);
    };
    let warnings = spec
        .defs
        .iter()
        .filter(|d| !r.used.contains(d.name.name.as_str()))
        .map(|d| {
            Diagnostic::warning(format!("`{}` is defined but never used", d.name.name))
                .with_code("W0101")
                .with_primary(Label::new(d.name.span, "unused definition"))
        })
        .collect();
    let mut atoms = Vec::new();
    let mut labels = r.labels;
    labels.sort_by_key(|&(_, index)| index);
    for (name, index) in labels {
        atoms.push(Atom {
            name,
            kind: AtomKind::Label { index },
        });
    }
    for (name, predicate, text) in r.preds {
        atoms.push(Atom {
            name,
            kind: AtomKind::Predicate { predicate, text },
        });
    }
    // Atoms removed by the constructors' identities (`a U a` …) are kept: the
    // automaton ignores them, and the STL form may still mention them.
    let stl = lower_stl(&spec.formula, &r.defs, &atoms, env);
    Ok(Resolved {
        arena: r.arena,
        formula,
        atoms,
        warnings,
        formula_span: spec.formula.span,
        stl,
    })
}

struct Resolver<'a> {
    env: Option<&'a Env>,
    source: &'a str,
    defs: HashMap<&'a str, &'a ast::Def>,
    arena: Arena,
    /// Labels used, with their index (env order or first use).
    labels: Vec<(String, usize)>,
    /// Low-level atoms, in order of first use, with their text.
    preds: Vec<(String, stl::Predicate, String)>,
    errors: Vec<Diagnostic>,
    used: HashSet<&'a str>,
    /// Each macro's size and nesting once expanded ([`Resolver::measure`]).
    measures: HashMap<&'a str, Measure>,
    /// Each macro expanded (once, where it is defined); `None` if it failed.
    /// With it, the bounded-operator steps of one use.
    expanded: HashMap<&'a str, (Option<Formula>, u64)>,
    /// Limits hit (at most one per code), reported even from inside a
    /// definition whose other errors were reported where it is defined.
    limits: Vec<Diagnostic>,
    /// Expression nodes expanded so far (bounded by [`MAX_WORK`]).
    work: u64,
    /// `X` steps written by expanding bounded operators so far (bounded by
    /// [`MAX_BOUNDED_STEPS`]).
    steps: u64,
}

/// Definitions may nest (a macro using a macro); this bounds the nesting.
const MAX_EXPANSION: usize = 64;

/// Upper bound on the nodes of the formula with every macro expanded (the
/// tree, not the shared DAG: the STL form is a tree). A formula of 4 million
/// terms is allowed; repeated doubling by `let` is refused before any of it is
/// expanded.
pub const MAX_EXPANDED: u64 = 1 << 22;

/// Upper bound on the `X` steps that expanding bounded operators writes, in
/// all: `F[a,b]` and `G[a,b]` cost b, `X[n]` n, `U[a,b]` a + b. The translation's
/// cost grows with the square of the chain it gets (each tableau state is a
/// suffix of the chain), so 256 steps compile in about two seconds and
/// `F[4000,4096] p` is refused at once.
pub const MAX_BOUNDED_STEPS: u64 = 256;

/// Upper bound on arithmetic nodes expanded in all (every definition checked,
/// every predicate resolved): a backstop on the total time of resolution.
pub const MAX_WORK: u64 = 16 * MAX_EXPANDED;

/// The size and macro nesting of a formula with every macro expanded.
#[derive(Clone, Copy, Debug, Default)]
struct Measure {
    /// Tree nodes, saturating.
    size: u64,
    /// Macros nested inside one another (0: none used).
    nesting: usize,
    /// A macro beyond the limits is used (its error is already reported).
    broken: bool,
}

impl<'a> Resolver<'a> {
    fn error(&mut self, d: Diagnostic) -> Option<Formula> {
        self.errors.push(d);
        None
    }

    fn limit(&mut self, d: Diagnostic) {
        if !self.limits.iter().any(|e| e.code == d.code) {
            self.limits.push(d);
        }
    }

    fn budget_ok(&mut self, span: Span) -> bool {
        if self.arena.len() > MAX_NODES {
            self.limit(
                Diagnostic::error("the formula is too large after expanding bounded operators")
                    .with_code("E0110")
                    .with_primary(Label::new(span, "while expanding this"))
                    .with_hint(format!(
                        "the limit is {MAX_NODES} distinct subformulas; use smaller bounds"
                    )),
            );
            return false;
        }
        true
    }

    /// Counts `cost` expansion steps of the bounded operator at `span`.
    fn spend_steps(&mut self, cost: u64, span: Span) -> Option<()> {
        self.steps += cost;
        if self.steps <= MAX_BOUNDED_STEPS {
            return Some(());
        }
        self.limit(
            Diagnostic::error(format!(
                "bounded operators expand to more than {MAX_BOUNDED_STEPS} steps"
            ))
            .with_code("E0116")
            .with_primary(Label::new(span, format!("{} steps so far, with this", self.steps)))
            .with_hint(
                "the automaton spells every step of a bound out; use smaller bounds, or unbounded F/G where the exact step does not matter",
            ),
        );
        None
    }

    fn label(&mut self, name: &str) -> Formula {
        if !self.labels.iter().any(|(n, _)| n == name) {
            let index = match self.env {
                Some(env) => env.label_index(name).unwrap_or(usize::MAX),
                None => self.labels.len(),
            };
            self.labels.push((name.to_string(), index));
        }
        self.arena.ap(name)
    }

    fn low_level(&mut self, name: &str, p: stl::Predicate, text: String) -> Formula {
        if !self.preds.iter().any(|(n, ..)| n == name) {
            self.preds.push((name.to_string(), p, text));
        }
        self.arena.ap(name)
    }

    /// The size and macro nesting of `f` once expanded, from the measures of
    /// the macros defined so far (linear in `f`; recursion is bounded by the
    /// parser's depth limit, chains are loops).
    fn measure(&self, f: &ast::Formula) -> Measure {
        let one = |size: u64, nesting: usize| Measure {
            size,
            nesting,
            broken: false,
        };
        let join = |a: Measure, b: Measure| Measure {
            size: a.size.saturating_add(b.size),
            nesting: a.nesting.max(b.nesting),
            broken: a.broken || b.broken,
        };
        match &f.kind {
            FormulaKind::Bool(_) => one(1, 0),
            FormulaKind::Pred(p) => join(
                one(1, 0),
                join(self.measure_expr(&p.lhs), self.measure_expr(&p.rhs)),
            ),
            FormulaKind::Atom(name) => match self.measures.get(name.as_str()) {
                Some(m) => Measure {
                    nesting: m.nesting + 1,
                    ..*m
                },
                None => one(1, 0),
            },
            FormulaKind::Unary { arg, .. } => join(one(1, 0), self.measure(arg)),
            FormulaKind::Binary { lhs, rhs, .. } => {
                join(one(1, 0), join(self.measure(lhs), self.measure(rhs)))
            }
            FormulaKind::Chain { operands, .. } => operands
                .iter()
                .fold(one(1, 0), |acc, g| join(acc, self.measure(g))),
        }
    }

    /// [`Resolver::measure`] for an arithmetic expression.
    fn measure_expr(&self, e: &ast::Expr) -> Measure {
        let one = Measure {
            size: 1,
            nesting: 0,
            broken: false,
        };
        let join = |a: Measure, b: Measure| Measure {
            size: a.size.saturating_add(b.size),
            nesting: a.nesting.max(b.nesting),
            broken: a.broken || b.broken,
        };
        match &e.kind {
            ExprKind::Num(_) => one,
            ExprKind::Name(name) => match self.measures.get(name.as_str()) {
                Some(m) => Measure {
                    nesting: m.nesting + 1,
                    ..*m
                },
                None => one,
            },
            ExprKind::Vector(items) | ExprKind::Call(_, items) => items
                .iter()
                .fold(one, |acc, x| join(acc, self.measure_expr(x))),
            ExprKind::Index(x, _) | ExprKind::Neg(x) => join(one, self.measure_expr(x)),
            ExprKind::Binary(_, a, b) => {
                join(one, join(self.measure_expr(a), self.measure_expr(b)))
            }
        }
    }

    /// Reports (at `span`, naming `what`) a measure beyond the limits.
    fn within_limits(&mut self, m: Measure, span: Span, what: &str) -> bool {
        if m.broken {
            return false;
        }
        if m.nesting > MAX_EXPANSION {
            self.errors.push(
                Diagnostic::error("definitions nest too deeply")
                    .with_code("E0111")
                    .with_primary(Label::new(
                        span,
                        format!("{what} nests {} definitions", m.nesting),
                    ))
                    .with_hint(format!(
                        "at most {MAX_EXPANSION} definitions may use one another in a chain"
                    )),
            );
            return false;
        }
        if m.size > MAX_EXPANDED {
            let size = if m.size == u64::MAX {
                "more than 2^64".to_string()
            } else {
                m.size.to_string()
            };
            self.errors.push(
                Diagnostic::error("the formula is too large once its definitions are expanded")
                    .with_code("E0110")
                    .with_primary(Label::new(span, format!("{what} expands to {size} nodes")))
                    .with_hint(format!(
                        "the limit is {MAX_EXPANDED} nodes; a definition used twice in the next one doubles the size"
                    )),
            );
            return false;
        }
        true
    }

    fn formula(&mut self, f: &'a ast::Formula) -> Option<Formula> {
        match &f.kind {
            FormulaKind::Bool(b) => Some(self.arena.constant(*b)),
            FormulaKind::Atom(name) => self.atom(name, f.span),
            FormulaKind::Pred(p) => {
                let pred = self.predicate(p)?;
                let name = print::formula(f);
                Some(self.low_level(&name, pred, name.clone()))
            }
            FormulaKind::Unary { op, bound, arg } => {
                let g = self.formula(arg)?;
                if !self.budget_ok(f.span) {
                    return None;
                }
                if let Some(b) = bound {
                    let cost = u64::from(b.hi.unwrap_or(b.lo));
                    self.spend_steps(cost, f.span)?;
                }
                Some(self.unary(*op, bound.as_ref(), g))
            }
            FormulaKind::Binary {
                op,
                bound,
                lhs,
                rhs,
            } => {
                let l = self.formula(lhs);
                let r = self.formula(rhs);
                let (l, r) = (l?, r?);
                if !self.budget_ok(f.span) {
                    return None;
                }
                if let Some(b) = bound {
                    let cost = u64::from(b.lo) + u64::from(b.hi.unwrap_or(b.lo));
                    self.spend_steps(cost, f.span)?;
                }
                Some(self.binary(*op, bound.as_ref(), l, r))
            }
            FormulaKind::Chain { op, operands } => {
                // Every operand is resolved, so that all their errors are reported.
                let parts: Vec<Option<Formula>> =
                    operands.iter().map(|g| self.formula(g)).collect();
                let parts: Vec<Formula> = parts.into_iter().collect::<Option<_>>()?;
                if !self.budget_ok(f.span) {
                    return None;
                }
                Some(match op {
                    BinaryOp::Or => self.arena.or(parts),
                    BinaryOp::And => self.arena.and(parts),
                    _ => balanced(parts, &mut |l, r| self.binary(*op, None, l, r)),
                })
            }
        }
    }

    fn unary(&mut self, op: UnaryOp, bound: Option<&ast::Bound>, g: Formula) -> Formula {
        let a = &mut self.arena;
        match (op, bound) {
            (UnaryOp::Not, _) => a.not(g),
            (UnaryOp::Next, None) => a.next(g),
            (UnaryOp::Next, Some(b)) => a.next_n(g, b.lo),
            (UnaryOp::Finally, None) => a.finally(g),
            (UnaryOp::Globally, None) => a.globally(g),
            (UnaryOp::Finally | UnaryOp::Globally, Some(b)) => {
                let is_f = op == UnaryOp::Finally;
                let inner = match b.hi {
                    None => {
                        if is_f {
                            a.finally(g)
                        } else {
                            a.globally(g)
                        }
                    }
                    Some(hi) => {
                        let mut acc = g;
                        for _ in b.lo..hi {
                            let x = a.next(acc);
                            acc = if is_f { a.or2(g, x) } else { a.and2(g, x) };
                        }
                        acc
                    }
                };
                a.next_n(inner, b.lo)
            }
        }
    }

    fn binary(
        &mut self,
        op: BinaryOp,
        bound: Option<&ast::Bound>,
        l: Formula,
        r: Formula,
    ) -> Formula {
        let a = &mut self.arena;
        match op {
            BinaryOp::Implies => a.implies(l, r),
            BinaryOp::Iff => a.equiv(l, r),
            BinaryOp::Or => a.or2(l, r),
            BinaryOp::Xor => a.xor(l, r),
            BinaryOp::And => a.and2(l, r),
            BinaryOp::Release => a.release(l, r),
            BinaryOp::WeakUntil => a.weak_until(l, r),
            BinaryOp::StrongRelease => a.strong_release(l, r),
            BinaryOp::Until => match bound {
                None => a.until(l, r),
                Some(b) => {
                    let tail = match b.hi {
                        None => a.until(l, r),
                        Some(hi) => {
                            let mut acc = r;
                            for _ in b.lo..hi {
                                let x = a.next(acc);
                                let lx = a.and2(l, x);
                                acc = a.or2(r, lx);
                            }
                            acc
                        }
                    };
                    let tail = a.next_n(tail, b.lo);
                    // l must hold at steps 0 .. lo-1.
                    let mut before = Vec::new();
                    for k in 0..b.lo {
                        before.push(a.next_n(l, k));
                    }
                    before.push(tail);
                    a.and(before)
                }
            },
        }
    }

    fn atom(&mut self, name: &str, span: Span) -> Option<Formula> {
        if let Some(&def) = self.defs.get(name) {
            self.used.insert(def.name.name.as_str());
            return match &def.value {
                DefValue::Formula(f) => {
                    if let FormulaKind::Pred(p) = &f.kind {
                        let pred = self.predicate(p)?;
                        return Some(self.low_level(name, pred, print::formula(f)));
                    }
                    // Expanded where it was defined; its errors were reported there.
                    let (body, steps) = self.expanded.get(name).copied()?;
                    self.spend_steps(steps, span)?;
                    body
                }
                DefValue::Expr(e) => self.error(
                    Diagnostic::error(format!(
                        "`{name}` is an arithmetic expression, not a proposition"
                    ))
                    .with_code("E0103")
                    .with_primary(Label::new(span, "used as a proposition here"))
                    .with_secondary(Label::new(e.span, "defined as this expression"))
                    .with_hint(format!(
                        "compare it to make a predicate, e.g. `{name} < 0.1`"
                    )),
                ),
            };
        }
        let Some(env) = self.env else {
            return Some(self.label(name));
        };
        if env.label_index(name).is_some() {
            return Some(self.label(name));
        }
        if let Some(sig) = env.signals.get(name) {
            let example = if sig.index.len() > 1 {
                format!("`norm({name}) < 0.5` or `{name}[0] > 0.1`")
            } else {
                format!("`{name} > 0.04`")
            };
            return self.error(
                Diagnostic::error(format!("signal `{name}` used as a proposition"))
                    .with_code("E0104")
                    .with_primary(Label::new(span, "a signal, not a label"))
                    .with_hint(format!(
                        "signals appear only inside predicates, e.g. {example}"
                    )),
            );
        }
        if let Some(glued) = self.glued_prefix(name, span) {
            let ops = &glued[..glued.len() - name.len()];
            let whole = Span::new(span.start as usize - ops.len(), span.end as usize);
            return self.error(
                Diagnostic::error(format!("`{glued}` reads as `{ops}` applied to `{name}`, an unknown name"))
                    .with_code("E0105")
                    .with_primary(Label::new(whole, format!("the label `{glued}`?")))
                    .with_hint(format!(
                        "a name starting with F, G or X followed by a letter reads as operators; quote the label: \"{glued}\""
                    )),
            );
        }
        let mut d = Diagnostic::error(format!("unknown name `{name}`"))
            .with_code("E0105")
            .with_primary(Label::new(span, "not a label of the env, nor a definition"));
        let candidates: Vec<&str> = env
            .labels
            .iter()
            .map(String::as_str)
            .chain(self.defs.keys().copied())
            .collect();
        if let Some(s) = did_you_mean(name, candidates.iter().copied()) {
            d = d.with_hint(format!("did you mean `{s}`?"));
        } else {
            d = d.with_hint(format!(
                "the labels of this env are {}",
                env.labels.join(", ")
            ));
        }
        self.error(d)
    }

    /// If the source shows `name` glued to F/G/X letters that together form a label
    /// (`Fridge_open` lexed as `F ridge_open`), that whole word.
    fn glued_prefix(&self, name: &str, span: Span) -> Option<String> {
        let env = self.env?;
        let before = self.source.get(..span.start as usize)?;
        let prefix: String = before
            .chars()
            .rev()
            .take_while(|c| matches!(c, 'F' | 'G' | 'X'))
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        (1..=prefix.len()).find_map(|k| {
            let whole = format!("{}{name}", &prefix[prefix.len() - k..]);
            env.label_index(&whole).map(|_| whole)
        })
    }

    fn predicate(&mut self, p: &'a ast::Predicate) -> Option<stl::Predicate> {
        let l = self.expr(&p.lhs);
        let r = self.expr(&p.rhs);
        let (l, r) = (l?, r?);
        let mut ok = true;
        for (e, ast_e) in [(&l, &p.lhs), (&r, &p.rhs)] {
            if let Shape::Vector(n) = e.shape() {
                ok = false;
                self.errors.push(
                    Diagnostic::error(format!(
                        "cannot compare a vector of {n} with `{}`",
                        p.cmp.symbol()
                    ))
                    .with_code("E0106")
                    .with_primary(Label::new(ast_e.span, format!("a vector of {n}")))
                    .with_hint(
                        "compare a scalar: its norm `norm(v)`, a component `v[i]`, or `dot(v, w)`",
                    ),
                );
            }
        }
        ok.then_some(stl::Predicate {
            lhs: l,
            cmp: p.cmp,
            rhs: r,
        })
    }

    fn expr(&mut self, e: &'a ast::Expr) -> Option<stl::Expr> {
        self.work += 1;
        if self.work > MAX_WORK {
            self.limit(
                Diagnostic::error("the spec's definitions take too much work to expand")
                    .with_code("E0110")
                    .with_primary(Label::new(e.span, "the limit was reached expanding this"))
                    .with_hint(format!(
                        "the limit is {MAX_WORK} expression nodes expanded in all; use fewer or smaller definitions"
                    )),
            );
            return None;
        }
        match &e.kind {
            ExprKind::Num(v) => Some(stl::Expr::Const(*v)),
            ExprKind::Name(name) => self.expr_name(name, e.span),
            ExprKind::Vector(items) => {
                let mut out = Vec::new();
                let mut ok = true;
                for it in items {
                    match self.expr(it) {
                        Some(x) if x.shape() == Shape::Scalar => out.push(x),
                        Some(x) => {
                            ok = false;
                            self.errors.push(
                                Diagnostic::error("vectors cannot be nested")
                                    .with_code("E0107")
                                    .with_primary(Label::new(
                                        it.span,
                                        format!("this is {}", x.shape()),
                                    ))
                                    .with_hint("the components of a vector literal are scalars"),
                            );
                        }
                        None => ok = false,
                    }
                }
                ok.then_some(stl::Expr::Vector(out))
            }
            ExprKind::Index(base, idx) => {
                let b = self.expr(base)?;
                match b.shape() {
                    Shape::Vector(n) if (idx.value as usize) < n => {
                        Some(stl::Expr::Index(Box::new(b), idx.value))
                    }
                    Shape::Vector(n) => {
                        self.errors.push(
                            Diagnostic::error(format!("index {} is out of range", idx.value))
                                .with_code("E0108")
                                .with_primary(Label::new(
                                    idx.span,
                                    format!("valid indices are 0 to {}", n - 1),
                                ))
                                .with_secondary(Label::new(base.span, format!("a vector of {n}"))),
                        );
                        None
                    }
                    Shape::Scalar => {
                        self.errors.push(
                            Diagnostic::error("cannot index a scalar")
                                .with_code("E0108")
                                .with_primary(Label::new(base.span, "a scalar"))
                                .with_secondary(Label::new(idx.span, "index")),
                        );
                        None
                    }
                }
            }
            ExprKind::Neg(x) => Some(stl::Expr::Neg(Box::new(self.expr(x)?))),
            ExprKind::Binary(op, a, b) => {
                let x = self.expr(a);
                let y = self.expr(b);
                let (x, y) = (x?, y?);
                let (sx, sy) = (x.shape(), y.shape());
                let ok = match op {
                    ArithOp::Add | ArithOp::Sub => sx == sy,
                    ArithOp::Mul => sx == sy || sx == Shape::Scalar || sy == Shape::Scalar,
                    ArithOp::Div => sx == sy || sy == Shape::Scalar,
                };
                if !ok {
                    self.errors.push(
                        Diagnostic::error(format!("dimension mismatch in `{}`", op.symbol()))
                            .with_code("E0109")
                            .with_primary(Label::new(a.span, format!("this is {sx}")))
                            .with_secondary(Label::new(b.span, format!("this is {sy}")))
                            .with_hint(match op {
                                ArithOp::Add | ArithOp::Sub => "both operands need the same shape",
                                ArithOp::Mul => {
                                    "multiply vectors of the same length, or by a scalar"
                                }
                                ArithOp::Div => {
                                    "divide by a scalar or by a vector of the same length"
                                }
                            }),
                    );
                    return None;
                }
                Some(stl::Expr::Bin(*op, Box::new(x), Box::new(y)))
            }
            ExprKind::Call(func, args) => {
                let mut out = Vec::new();
                for a in args {
                    out.push(self.expr(a));
                }
                let out: Vec<stl::Expr> = out.into_iter().collect::<Option<_>>()?;
                let shapes: Vec<Shape> = out.iter().map(stl::Expr::shape).collect();
                let same = shapes.windows(2).all(|w| w[0] == w[1]);
                if matches!(func, Func::Dot | Func::Min | Func::Max) && !same {
                    let mut d =
                        Diagnostic::error(format!("dimension mismatch in `{}`", func.name()))
                            .with_code("E0109")
                            .with_primary(Label::new(
                                args[0].span,
                                format!("this is {}", shapes[0]),
                            ));
                    for (a, s) in args.iter().zip(&shapes).skip(1) {
                        d = d.with_secondary(Label::new(a.span, format!("this is {s}")));
                    }
                    self.errors
                        .push(d.with_hint("all arguments need the same shape"));
                    return None;
                }
                Some(stl::Expr::Call(*func, out))
            }
        }
    }

    /// A name in arithmetic. Definitions nest at most [`MAX_EXPANSION`] deep
    /// here: every root expanded was measured first ([`Resolver::measure`]).
    fn expr_name(&mut self, name: &str, span: Span) -> Option<stl::Expr> {
        if let Some(&def) = self.defs.get(name) {
            self.used.insert(def.name.name.as_str());
            return match &def.value {
                DefValue::Expr(e) => {
                    let before = self.errors.len();
                    let out = self.expr(e);
                    self.errors.truncate(before);
                    out
                }
                DefValue::Formula(ast::Formula {
                    kind: FormulaKind::Atom(alias),
                    ..
                }) => self.expr_name(alias, span),
                DefValue::Formula(f) => self.error_expr(
                    Diagnostic::error(format!("`{name}` is a proposition, not a number"))
                        .with_code("E0112")
                        .with_primary(Label::new(span, "used in arithmetic here"))
                        .with_secondary(Label::new(f.span, "defined as this formula")),
                ),
            };
        }
        let Some(env) = self.env else {
            return self.error_expr(
                Diagnostic::error(format!(
                    "`{name}` is used in arithmetic, but there are no signals"
                ))
                .with_code("E0113")
                .with_primary(Label::new(span, "a proposition, not a signal"))
                .with_hint(
                    "without --env every name is a label; pass --env ENV.json to declare signals",
                ),
            );
        };
        if let Some(sig) = env.signals.get(name) {
            return Some(match sig.index.as_slice() {
                [i] => stl::Expr::State(*i),
                idx => stl::Expr::Vector(idx.iter().map(|&i| stl::Expr::State(i)).collect()),
            });
        }
        if env.label_index(name).is_some() {
            return self.error_expr(
                Diagnostic::error(format!("label `{name}` used in arithmetic"))
                    .with_code("E0114")
                    .with_primary(Label::new(span, "a proposition, not a signal"))
                    .with_hint(
                        "labels are true or false; only signals have values to compute with",
                    ),
            );
        }
        let mut d = Diagnostic::error(format!("unknown signal `{name}`"))
            .with_code("E0115")
            .with_primary(Label::new(
                span,
                "not a signal of the env, nor a definition",
            ));
        let candidates: Vec<&str> = env
            .signals
            .keys()
            .map(String::as_str)
            .chain(self.defs.keys().copied())
            .collect();
        d = match did_you_mean(name, candidates.iter().copied()) {
            Some(s) => d.with_hint(format!("did you mean `{s}`?")),
            None if env.signals.is_empty() => d.with_hint("this env declares no signals"),
            None => d.with_hint(format!(
                "the signals of this env are {}",
                env.signals.keys().cloned().collect::<Vec<_>>().join(", ")
            )),
        };
        self.error_expr(d)
    }

    fn error_expr(&mut self, d: Diagnostic) -> Option<stl::Expr> {
        self.errors.push(d);
        None
    }
}

/// `xs` combined pairwise into a balanced tree (depth log n, not n).
fn balanced<T>(mut xs: Vec<T>, f: &mut impl FnMut(T, T) -> T) -> T {
    if xs.len() == 1 {
        return xs.pop().expect("one item");
    }
    let r = xs.split_off(xs.len() / 2);
    let l = balanced(xs, f);
    let r = balanced(r, f);
    f(l, r)
}

/// The spec's formula as STL: macros expanded, predicates as atom indices (in
/// the order of the predicate atoms of `atoms`), labels as label indices (env
/// order, or order of first use without an env). Resolution has already
/// succeeded, so every name is known.
fn lower_stl(
    f: &ast::Formula,
    defs: &HashMap<&str, &ast::Def>,
    atoms: &[Atom],
    env: Option<&Env>,
) -> stl::robustness::Stl {
    use stl::robustness::Stl;
    let preds: Vec<&str> = atoms
        .iter()
        .filter(|a| matches!(a.kind, AtomKind::Predicate { .. }))
        .map(|a| a.name.as_str())
        .collect();
    let label_index = |name: &str| -> u32 {
        match env {
            Some(e) => e.label_index(name).unwrap_or(0) as u32,
            None => atoms
                .iter()
                .find(|a| a.name == name)
                .and_then(|a| match a.kind {
                    AtomKind::Label { index } => Some(index as u32),
                    AtomKind::Predicate { .. } => None,
                })
                .unwrap_or(0),
        }
    };
    let pred_index = |name: &str| preds.iter().position(|p| *p == name).unwrap_or(0) as u32;
    fn go(
        f: &ast::Formula,
        defs: &HashMap<&str, &ast::Def>,
        label_index: &dyn Fn(&str) -> u32,
        pred_index: &dyn Fn(&str) -> u32,
    ) -> Stl {
        let rec = |g: &ast::Formula| go(g, defs, label_index, pred_index);
        match &f.kind {
            FormulaKind::Bool(true) => Stl::True,
            FormulaKind::Bool(false) => Stl::False,
            FormulaKind::Atom(name) => match defs.get(name.as_str()).map(|d| &d.value) {
                Some(DefValue::Formula(g)) if matches!(g.kind, FormulaKind::Pred(_)) => {
                    Stl::Atom(pred_index(name))
                }
                Some(DefValue::Formula(g)) => rec(g),
                _ => Stl::Label(label_index(name)),
            },
            FormulaKind::Pred(_) => Stl::Atom(pred_index(&print::formula(f))),
            FormulaKind::Unary { op, bound, arg } => {
                let x = Box::new(rec(arg));
                match (op, bound) {
                    (UnaryOp::Not, _) => Stl::Not(x),
                    (UnaryOp::Next, None) => Stl::Next(x),
                    (UnaryOp::Next, Some(b)) => {
                        let mut out = *x;
                        for _ in 0..b.lo {
                            out = Stl::Next(Box::new(out));
                        }
                        out
                    }
                    (UnaryOp::Finally, b) => {
                        Stl::Eventually(b.map_or(0, |b| b.lo), b.and_then(|b| b.hi), x)
                    }
                    (UnaryOp::Globally, b) => {
                        Stl::Always(b.map_or(0, |b| b.lo), b.and_then(|b| b.hi), x)
                    }
                }
            }
            FormulaKind::Binary {
                op,
                bound,
                lhs,
                rhs,
            } => {
                let (l, r) = (rec(lhs), rec(rhs));
                let flat = |l: Stl, r: Stl, and: bool| -> Stl {
                    let mut v = Vec::new();
                    for x in [l, r] {
                        match (x, and) {
                            (Stl::And(xs), true) | (Stl::Or(xs), false) => v.extend(xs),
                            (x, _) => v.push(x),
                        }
                    }
                    if and { Stl::And(v) } else { Stl::Or(v) }
                };
                match op {
                    BinaryOp::And => flat(l, r, true),
                    BinaryOp::Or => flat(l, r, false),
                    BinaryOp::Implies => Stl::Implies(Box::new(l), Box::new(r)),
                    BinaryOp::Iff => Stl::Iff(Box::new(l), Box::new(r)),
                    BinaryOp::Xor => Stl::Xor(Box::new(l), Box::new(r)),
                    BinaryOp::Until => Stl::Until(
                        bound.map_or(0, |b| b.lo),
                        bound.and_then(|b| b.hi),
                        Box::new(l),
                        Box::new(r),
                    ),
                    BinaryOp::WeakUntil => Stl::WeakUntil(Box::new(l), Box::new(r)),
                    BinaryOp::Release => Stl::Release(Box::new(l), Box::new(r)),
                    BinaryOp::StrongRelease => Stl::StrongRelease(Box::new(l), Box::new(r)),
                }
            }
            FormulaKind::Chain { op, operands } => {
                let mut parts = Vec::with_capacity(operands.len());
                for g in operands {
                    match (rec(g), op) {
                        (Stl::And(xs), BinaryOp::And) | (Stl::Or(xs), BinaryOp::Or) => {
                            parts.extend(xs)
                        }
                        (x, _) => parts.push(x),
                    }
                }
                match op {
                    BinaryOp::And => Stl::And(parts),
                    BinaryOp::Or => Stl::Or(parts),
                    _ => balanced(parts, &mut |l, r| Stl::Xor(Box::new(l), Box::new(r))),
                }
            }
        }
    }
    go(f, defs, &label_index, &pred_index)
}
