//! The errors of the interpreter: [`NnError`] (a message saying what and
//! where: bad files, bad models, shapes that do not fit at run time) and, when
//! a model is loaded, [`LoadError`], which tells apart a model that is fine
//! but uses a node this engine cannot run or differentiate
//! ([`UnsupportedNode`]: the model may still run on ONNX Runtime) from a
//! model or file that is bad.

use std::fmt;

/// A problem loading or running a model, with where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct NnError(pub String);

impl fmt::Display for NnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl std::error::Error for NnError {}

/// A node of an ONNX model that the engine cannot run or differentiate: an
/// operator outside the supported set, an attribute value it does not
/// implement, or integer values computed from float data.
#[derive(Clone, Debug, PartialEq)]
pub struct UnsupportedNode {
    /// The node's position in the graph.
    pub index: usize,
    /// The node's name (may be empty in a hand-written model).
    pub name: String,
    pub op_type: String,
    /// Why, e.g. "operator `Conv` is not supported (hint2 runs: …)".
    pub reason: String,
}

impl fmt::Display for UnsupportedNode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}",
            node_label(self.index, &self.op_type, &self.name),
            self.reason
        )
    }
}

/// "node 3 (Gemm `/fc1/Gemm`)", or "node 3 (Gemm)" for an unnamed node.
pub(crate) fn node_label(index: usize, op_type: &str, name: &str) -> String {
    if name.is_empty() {
        format!("node {index} ({op_type})")
    } else {
        format!("node {index} ({op_type} `{name}`)")
    }
}

/// Why a model could not be loaded into the engine.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The model uses a node the engine cannot run or differentiate.
    Unsupported(UnsupportedNode),
    /// The file or the model is bad (I/O, protobuf, external data, an
    /// undefined value, a malformed attribute, …).
    Invalid(NnError),
}

impl LoadError {
    /// The unsupported node, if that is why.
    pub fn unsupported(&self) -> Option<&UnsupportedNode> {
        match self {
            LoadError::Unsupported(u) => Some(u),
            LoadError::Invalid(_) => None,
        }
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Unsupported(u) => write!(f, "{u}"),
            LoadError::Invalid(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LoadError {}

impl From<NnError> for LoadError {
    fn from(e: NnError) -> LoadError {
        LoadError::Invalid(e)
    }
}

impl From<LoadError> for NnError {
    fn from(e: LoadError) -> NnError {
        match e {
            LoadError::Unsupported(u) => NnError(u.to_string()),
            LoadError::Invalid(e) => e,
        }
    }
}
