//! The table of diagnostic codes: every code a stage of the compiler reports,
//! with a one-line summary and an explanation (what `hint2c explain CODE`
//! prints, and what `docs/errors.md` lists; a test checks that both agree with
//! the codes the source emits).
//!
//! Codes by range: E00xx the parser, E01xx name resolution and limits, E02xx
//! the translation, E03xx the artifact; W… warnings.

/// One code: `(code, summary, explanation)`.
pub type Code = (&'static str, &'static str, &'static str);

pub const CODES: &[Code] = &[
    (
        "E0001",
        "the spec is empty",
        "A spec holds one LTL formula, after any `let` definitions. Write it, e.g. `F drawer_close & G !unsafe_region`.",
    ),
    (
        "E0002",
        "definitions but no formula",
        "The spec defines names with `let` but has no formula after them. The last line of a spec is the formula that uses the definitions.",
    ),
    (
        "E0003",
        "unexpected token",
        "Something stands where the grammar expects something else (the label says what). See grammar/hint2.ebnf for the precedence table and docs/spec-language.md for the syntax.",
    ),
    (
        "E0004",
        "missing operand",
        "A binary operator has nothing on one side, or a prefix operator has nothing after it: `a & & b`, `F`.",
    ),
    (
        "E0005",
        "unclosed delimiter",
        "A `(`, `[`, `\"` or `/*` is never closed. The secondary label shows where the closer was expected.",
    ),
    (
        "E0006",
        "unmatched closing delimiter",
        "A `)` or `]` has no opener before it.",
    ),
    (
        "E0007",
        "empty interval",
        "A bound `[lo,hi]` with lo > hi contains no step. Swap them.",
    ),
    (
        "E0008",
        "negative bound",
        "Bounds count steps from now; 0 is the current step.",
    ),
    (
        "E0009",
        "fractional bound",
        "Time is discrete: bounds are whole numbers of steps. Divide a duration by the env's `dt`.",
    ),
    (
        "E0010",
        "a range on X",
        "`X[n]` takes one step count, not a range; use `F[a,b]` or `G[a,b]` for windows.",
    ),
    (
        "E0011",
        "number too large",
        "A bound (at most 4096 steps), an index (at most 65535) or a literal beyond its limit.",
    ),
    (
        "E0012",
        "two formulas",
        "A spec has exactly one formula; combine them with `&`, or name one with `let`.",
    ),
    (
        "E0013",
        "definition after the formula",
        "`let` definitions come before the formula.",
    ),
    (
        "E0014",
        "missing `;`",
        "Every `let name = value` ends with `;`.",
    ),
    (
        "E0015",
        "keyword as a name",
        "`true`, `false`, `let` and the operator words cannot name a definition; quote a label that is spelt like one.",
    ),
    (
        "E0016",
        "expected a comparison",
        "An arithmetic expression stands where a formula is expected; compare it to make a predicate, e.g. `norm(p) < 0.1`.",
    ),
    (
        "E0017",
        "number as a formula",
        "Only 0 and 1 are formulas (false and true); other numbers belong in predicates.",
    ),
    (
        "E0018",
        "`==` or `!=`",
        "Equality is not part of the language: signals are real-valued. Compare with a tolerance, e.g. `abs(x - c) < 0.01`.",
    ),
    (
        "E0019",
        "wrong number of arguments",
        "A function called with the wrong number of arguments (norm, abs: one; dot: two; min, max: two or more).",
    ),
    (
        "E0020",
        "nesting too deep",
        "Parentheses and prefix operators nest at most 200 levels. Split the spec with `let` definitions.",
    ),
    (
        "E0021",
        "unknown function",
        "The functions are norm, abs, dot, min and max.",
    ),
    (
        "E0022",
        "name too long",
        "Labels, signals and definitions have names of at most 256 bytes.",
    ),
    ("E0101", "defined twice", "Each `let` name is defined once."),
    (
        "E0102",
        "a definition hides the env",
        "A `let` name is already a label or a signal of the env; choose another name.",
    ),
    (
        "E0103",
        "arithmetic used as a proposition",
        "The name is bound to an arithmetic expression; compare it to make a predicate, e.g. `x < 0.1`.",
    ),
    (
        "E0104",
        "signal used as a proposition",
        "Signals appear only inside predicates, e.g. `norm(pos) < 0.5`; labels are the propositions.",
    ),
    (
        "E0105",
        "unknown name",
        "A name in a formula is a `let` definition above it or a label of the env. A name glued to F, G or X (`Fridge_open`) reads as operators: quote it.",
    ),
    (
        "E0106",
        "vector compared",
        "A comparison needs scalars on both sides; take a component (`p[0]`) or a norm.",
    ),
    ("E0107", "nested vectors", "Vectors hold scalars only."),
    (
        "E0108",
        "bad index",
        "An index beyond the vector's length, or an index on a scalar.",
    ),
    (
        "E0109",
        "dimension mismatch",
        "The operands of an arithmetic operator or a function have shapes that do not fit (vectors of different lengths; a vector where a scalar is needed).",
    ),
    (
        "E0110",
        "too large once expanded",
        "The formula with its definitions expanded is larger than 4,194,304 nodes (a definition used twice in the next one doubles it), expanding bounded operators made more than 1,000,000 distinct subformulas, or expanding the expressions took more than 16 times that work.",
    ),
    (
        "E0111",
        "definitions nest too deeply",
        "At most 64 definitions may use one another in a chain.",
    ),
    (
        "E0112",
        "proposition used as a number",
        "The name is bound to a formula, not an arithmetic expression.",
    ),
    (
        "E0113",
        "arithmetic without signals",
        "Predicates need signals, which come from an env; compile with --env.",
    ),
    (
        "E0114",
        "label used in arithmetic",
        "Labels are propositions; arithmetic is over signals.",
    ),
    (
        "E0115",
        "unknown signal",
        "A name in arithmetic is a signal of the env or an expression definition.",
    ),
    (
        "E0116",
        "bounded operators too long",
        "Bounded operators are spelt out step by step in the automaton: at most 256 steps in all (F[a,b] and G[a,b] cost b, X[n] n, U[a,b] a + b). Use smaller bounds, or F/G without bounds where the exact step does not matter.",
    ),
    (
        "E0201",
        "no deterministic Büchi automaton",
        "The formula is a persistence or reactivity property (e.g. `F G p`), which no deterministic Büchi automaton recognizes; hint2 needs a recurrence formula. The message shows a witness word.",
    ),
    (
        "E0202",
        "translation limit",
        "The formula has more than 16 propositions (64 for `inspect --hoa/--dot` without an env, translated with BDD labels: within 16 propositions syntactic obligations and `G F` conjunctions, past them every formula), a stage of the translation would exceed --max-states states (the message names the stage), a memory bound (explicit letter sets, BDD nodes, product edges, the edges of one product state) is reached, or the printed labels would hold more than `inspect --max-cubes` cubes. Raise --max-states or --max-cubes, or simplify the spec.",
    ),
    (
        "E0301",
        "the artifact cannot be built",
        "The env's Σ_M has more than 4096 label sets (constrain the labels with exclusion groups), the spec has more than 12 labels and no env to say which label sets occur, or it has more low-level atoms than an artifact holds.",
    ),
    (
        "W0101",
        "unused definition",
        "A `let` definition is never used.",
    ),
    (
        "W0301",
        "not stutter-invariant relative to the env",
        "How long a label set is held changes the automaton's state (Definition 1); Proposition 1's distribution of automaton states is then approximate from that state. The message shows the state and the label set. With --strict it is an error.",
    ),
    (
        "W0302",
        "liveness over low-level atoms",
        "A liveness obligation waits on a low-level atom, which safety guidance does not steer toward.",
    ),
];

/// The entry of `code` (any letter case).
pub fn lookup(code: &str) -> Option<&'static Code> {
    CODES.iter().find(|c| c.0.eq_ignore_ascii_case(code))
}

/// The table as Markdown (docs/errors.md).
pub fn markdown() -> String {
    let mut s = String::from(
        "# Diagnostic codes\n\nEvery code the compiler reports; `hint2c explain CODE` prints one.\nThis file is generated from `crates/compiler/src/diagnostic/codes.rs`\n(`cargo run --example gen_errors_doc > docs/errors.md`; a test checks that\nthey agree).\n\n| code | summary | explanation |\n|---|---|---|\n",
    );
    for (code, summary, text) in CODES {
        s += &format!("| {code} | {summary} | {} |\n", text.replace('|', "\\|"));
    }
    s
}
