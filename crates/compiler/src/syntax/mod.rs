//! The front end: spec text to AST, with spans and syntax errors.
//!
//! [`parse_spec`] reads a spec file (`let` definitions, then one formula);
//! [`print::spec`] prints an AST back in hint2 syntax so that parsing the output
//! gives the same tree. The grammar is `grammar/hint2.ebnf`; [`parser`] mirrors it
//! production by production and [`lexer`] holds its lexical rules.

pub mod ast;
pub mod error;
pub mod lexer;
mod parser;
pub mod print;
pub mod span;

pub use error::{SyntaxError, SyntaxErrorKind};
pub use parser::{MAX_DEPTH, MAX_INDEX, MAX_STEPS};
pub use span::{LineIndex, Position, Span};

/// Parses a spec: `let` definitions, then exactly one formula.
pub fn parse_spec(src: &str) -> Result<ast::Spec, SyntaxError> {
    parser::Parser::new(src).spec()
}
