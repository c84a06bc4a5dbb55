//! The subset of ONNX's protobuf messages that hint2 reads and writes
//! (`onnx.proto`, IR version 8: ModelProto, GraphProto, NodeProto,
//! AttributeProto, TensorProto, ValueInfoProto with tensor types): hint2's
//! own types for them, read and written through `prost` messages (the `pb`
//! module, checked in).
//!
//! Decoding never panics: prost checks every length against the buffer and
//! bounds nesting, and a graph attribute inside a node is kept as bytes, not
//! descended. Unknown fields are skipped, as protobuf requires. Field numbers
//! are those of the ONNX specification.
//!
//! Cost: O(bytes) to decode or encode.

use std::fmt;

pub use super::external::{ExternalRef, external_data, load_external_data};

/// A decoding problem: what and where (a path of message fields).
#[derive(Clone, Debug, PartialEq)]
pub struct DecodeError(pub String);

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

type R<T> = Result<T, DecodeError>;

fn bad<T>(msg: impl Into<String>) -> R<T> {
    Err(DecodeError(msg.into()))
}

/// ONNX tensor element types hint2 understands.
pub const FLOAT: i32 = 1;
pub const INT32: i32 = 6;
pub const INT64: i32 = 7;
pub const DOUBLE: i32 = 11;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    pub ir_version: i64,
    /// (domain, version); the default domain is "".
    pub opsets: Vec<(String, i64)>,
    pub producer_name: String,
    pub producer_version: String,
    pub doc_string: String,
    pub graph: GraphProto,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct GraphProto {
    pub name: String,
    pub nodes: Vec<Node>,
    pub initializers: Vec<TensorProto>,
    pub inputs: Vec<ValueInfo>,
    pub outputs: Vec<ValueInfo>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Node {
    pub name: String,
    pub op_type: String,
    pub domain: String,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub attributes: Vec<Attribute>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Attribute {
    pub name: String,
    pub value: AttrValue,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AttrValue {
    Float(f32),
    Int(i64),
    String(Vec<u8>),
    Tensor(TensorProto),
    Floats(Vec<f32>),
    Ints(Vec<i64>),
    /// A graph, strings, tensors or sparse tensors: not used by any supported op.
    Unsupported(&'static str),
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct TensorProto {
    pub name: String,
    pub dims: Vec<i64>,
    pub data_type: i32,
    pub float_data: Vec<f32>,
    pub int32_data: Vec<i32>,
    pub int64_data: Vec<i64>,
    pub double_data: Vec<f64>,
    pub raw_data: Vec<u8>,
    /// `data_location` = EXTERNAL: the values are in a file beside the model,
    /// described by `external_data` (see [`external_data`]).
    pub external: bool,
    /// The `external_data` key/value pairs (`location`, `offset`, `length`,
    /// `checksum`), in file order.
    pub external_data: Vec<(String, String)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Dim {
    Value(i64),
    Param(String),
    Unknown,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct ValueInfo {
    pub name: String,
    /// Element type (0 when the value has no tensor type).
    pub elem_type: i32,
    /// None when the shape is not given.
    pub shape: Option<Vec<Dim>>,
}

impl TensorProto {
    /// Number of elements the dims say (None on a negative dim or overflow).
    pub fn numel(&self) -> Option<usize> {
        self.dims.iter().try_fold(1usize, |acc, &d| {
            usize::try_from(d).ok().and_then(|d| acc.checked_mul(d))
        })
    }

    /// The number of values, or an error naming the tensor.
    fn checked_numel(&self) -> R<usize> {
        self.numel()
            .ok_or_else(|| DecodeError(format!("tensor {}: bad dims {:?}", self.name, self.dims)))
    }

    /// `raw_data` as `n` little-endian values of `W` bytes each.
    fn raw_values<const W: usize>(&self, n: usize) -> R<impl Iterator<Item = [u8; W]> + '_> {
        if Some(self.raw_data.len()) != n.checked_mul(W) {
            return bad(format!(
                "tensor {}: {} raw bytes for {n} values of {W} bytes",
                self.name,
                self.raw_data.len()
            ));
        }
        Ok(self.raw_data.chunks_exact(W).map(|c| {
            let mut a = [0u8; W];
            a.copy_from_slice(c);
            a
        }))
    }

    /// `v` if it has the `n` values the dims say.
    fn with_count<T>(&self, v: Vec<T>, n: usize) -> R<Vec<T>> {
        if v.len() != n {
            return bad(format!(
                "tensor {}: {} values for dims {:?}",
                self.name,
                v.len(),
                self.dims
            ));
        }
        Ok(v)
    }

    fn check_inline(&self) -> R<()> {
        if self.external {
            return bad(format!(
                "tensor {}: its data is in an external file that was not loaded (load the model with `Graph::from_onnx_file`)",
                self.name
            ));
        }
        Ok(())
    }

    /// The size in bytes of one element of an ONNX element type.
    pub fn elem_size(data_type: i32) -> Option<usize> {
        Some(match data_type {
            2 | 3 | 9 => 1,       // uint8, int8, bool
            4 | 5 | 10 | 16 => 2, // uint16, int16, float16, bfloat16
            FLOAT | INT32 | 12 => 4,
            INT64 | DOUBLE | 13 => 8,
            _ => return None,
        })
    }

    /// The values as f32 (float or double tensors).
    pub fn to_f32(&self) -> R<Vec<f32>> {
        let n = self.checked_numel()?;
        self.check_inline()?;
        let raw = !self.raw_data.is_empty();
        let v: Vec<f32> = match self.data_type {
            FLOAT if raw => self.raw_values::<4>(n)?.map(f32::from_le_bytes).collect(),
            FLOAT => self.float_data.clone(),
            DOUBLE if raw => self
                .raw_values::<8>(n)?
                .map(|b| f64::from_le_bytes(b) as f32)
                .collect(),
            DOUBLE => self.double_data.iter().map(|&x| x as f32).collect(),
            t => {
                return bad(format!(
                    "tensor {}: element type {t} where a float tensor is needed",
                    self.name
                ));
            }
        };
        self.with_count(v, n)
    }

    /// The values as i64 (int64 or int32 tensors).
    pub fn to_i64(&self) -> R<Vec<i64>> {
        let n = self.checked_numel()?;
        self.check_inline()?;
        let raw = !self.raw_data.is_empty();
        let v: Vec<i64> = match self.data_type {
            INT64 if raw => self.raw_values::<8>(n)?.map(i64::from_le_bytes).collect(),
            INT64 => self.int64_data.clone(),
            INT32 if raw => self
                .raw_values::<4>(n)?
                .map(|b| i64::from(i32::from_le_bytes(b)))
                .collect(),
            INT32 => self.int32_data.iter().map(|&x| i64::from(x)).collect(),
            t => {
                return bad(format!(
                    "tensor {}: element type {t} where an integer tensor is needed",
                    self.name
                ));
            }
        };
        self.with_count(v, n)
    }

    /// A float tensor with its data as raw little-endian bytes (what hint2 writes).
    pub fn from_f32(name: &str, dims: &[usize], data: &[f32]) -> TensorProto {
        TensorProto {
            name: name.into(),
            dims: dims.iter().map(|&d| d as i64).collect(),
            data_type: FLOAT,
            raw_data: data.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ..Default::default()
        }
    }

    pub fn from_i64(name: &str, dims: &[usize], data: &[i64]) -> TensorProto {
        TensorProto {
            name: name.into(),
            dims: dims.iter().map(|&d| d as i64).collect(),
            data_type: INT64,
            raw_data: data.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ..Default::default()
        }
    }
}

impl ValueInfo {
    /// A float tensor value with the given dims (`None` = the symbolic batch).
    pub fn float(name: &str, dims: &[Option<usize>]) -> ValueInfo {
        ValueInfo {
            name: name.into(),
            elem_type: FLOAT,
            shape: Some(
                dims.iter()
                    .map(|d| match d {
                        Some(n) => Dim::Value(*n as i64),
                        None => Dim::Param("batch".into()),
                    })
                    .collect(),
            ),
        }
    }
}

// ------------------------------------------------------------- wire format

/// The protobuf messages of `onnx.proto` that hint2 reads and writes, as
/// `prost` messages (checked in: no protoc at build time; field numbers are
/// the ONNX specification's). prost encodes fields in tag order, as the ONNX
/// exporters do, and accepts repeated scalars packed or not.
mod pb {
    #[derive(Clone, PartialEq, prost::Message)]
    pub struct ModelProto {
        #[prost(int64, tag = "1")]
        pub ir_version: i64,
        #[prost(string, tag = "2")]
        pub producer_name: String,
        #[prost(string, tag = "3")]
        pub producer_version: String,
        #[prost(string, tag = "6")]
        pub doc_string: String,
        #[prost(message, optional, tag = "7")]
        pub graph: Option<GraphProto>,
        #[prost(message, repeated, tag = "8")]
        pub opset_import: Vec<OperatorSetIdProto>,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct OperatorSetIdProto {
        #[prost(string, tag = "1")]
        pub domain: String,
        #[prost(int64, tag = "2")]
        pub version: i64,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct GraphProto {
        #[prost(message, repeated, tag = "1")]
        pub node: Vec<NodeProto>,
        #[prost(string, tag = "2")]
        pub name: String,
        #[prost(message, repeated, tag = "5")]
        pub initializer: Vec<TensorProto>,
        #[prost(message, repeated, tag = "11")]
        pub input: Vec<ValueInfoProto>,
        #[prost(message, repeated, tag = "12")]
        pub output: Vec<ValueInfoProto>,
        /// Only noticed (refused), never read.
        #[prost(bytes = "vec", repeated, tag = "15")]
        pub sparse_initializer: Vec<Vec<u8>>,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct NodeProto {
        #[prost(string, repeated, tag = "1")]
        pub input: Vec<String>,
        #[prost(string, repeated, tag = "2")]
        pub output: Vec<String>,
        #[prost(string, tag = "3")]
        pub name: String,
        #[prost(string, tag = "4")]
        pub op_type: String,
        #[prost(message, repeated, tag = "5")]
        pub attribute: Vec<AttributeProto>,
        #[prost(string, tag = "7")]
        pub domain: String,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct AttributeProto {
        #[prost(string, tag = "1")]
        pub name: String,
        #[prost(float, optional, tag = "2")]
        pub f: Option<f32>,
        #[prost(int64, optional, tag = "3")]
        pub i: Option<i64>,
        #[prost(bytes = "vec", optional, tag = "4")]
        pub s: Option<Vec<u8>>,
        #[prost(message, optional, tag = "5")]
        pub t: Option<TensorProto>,
        /// A graph (6), graphs (11), strings (9), tensors (10): noticed, not
        /// read (no supported operator takes them).
        #[prost(bytes = "vec", optional, tag = "6")]
        pub g: Option<Vec<u8>>,
        #[prost(float, repeated, tag = "7")]
        pub floats: Vec<f32>,
        #[prost(int64, repeated, tag = "8")]
        pub ints: Vec<i64>,
        #[prost(bytes = "vec", repeated, tag = "9")]
        pub strings: Vec<Vec<u8>>,
        #[prost(bytes = "vec", repeated, tag = "10")]
        pub tensors: Vec<Vec<u8>>,
        #[prost(bytes = "vec", repeated, tag = "11")]
        pub graphs: Vec<Vec<u8>>,
        #[prost(int32, tag = "20")]
        pub r#type: i32,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct TensorProto {
        #[prost(int64, repeated, tag = "1")]
        pub dims: Vec<i64>,
        #[prost(int32, tag = "2")]
        pub data_type: i32,
        #[prost(float, repeated, tag = "4")]
        pub float_data: Vec<f32>,
        #[prost(int32, repeated, tag = "5")]
        pub int32_data: Vec<i32>,
        #[prost(int64, repeated, tag = "7")]
        pub int64_data: Vec<i64>,
        #[prost(string, tag = "8")]
        pub name: String,
        #[prost(bytes = "vec", tag = "9")]
        pub raw_data: Vec<u8>,
        #[prost(double, repeated, tag = "10")]
        pub double_data: Vec<f64>,
        #[prost(message, repeated, tag = "13")]
        pub external_data: Vec<StringStringEntryProto>,
        #[prost(int32, tag = "14")]
        pub data_location: i32,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct StringStringEntryProto {
        #[prost(string, tag = "1")]
        pub key: String,
        #[prost(string, tag = "2")]
        pub value: String,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct ValueInfoProto {
        #[prost(string, tag = "1")]
        pub name: String,
        #[prost(message, optional, tag = "2")]
        pub r#type: Option<TypeProto>,
    }

    /// Only the tensor type (field 1); sequences, maps and the rest are
    /// skipped as unknown fields.
    #[derive(Clone, PartialEq, prost::Message)]
    pub struct TypeProto {
        #[prost(message, optional, tag = "1")]
        pub tensor_type: Option<TensorTypeProto>,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct TensorTypeProto {
        /// Written even when 0, as `elem_type` is required.
        #[prost(int32, optional, tag = "1")]
        pub elem_type: Option<i32>,
        #[prost(message, optional, tag = "2")]
        pub shape: Option<TensorShapeProto>,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct TensorShapeProto {
        #[prost(message, repeated, tag = "1")]
        pub dim: Vec<Dimension>,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct Dimension {
        #[prost(oneof = "DimValue", tags = "1, 2")]
        pub value: Option<DimValue>,
    }

    #[derive(Clone, PartialEq, prost::Oneof)]
    pub enum DimValue {
        #[prost(int64, tag = "1")]
        DimValue(i64),
        #[prost(string, tag = "2")]
        DimParam(String),
    }
}

impl Model {
    /// Decodes a serialized `ModelProto`.
    pub fn decode(buf: &[u8]) -> R<Model> {
        use prost::Message;
        let m = pb::ModelProto::decode(buf).map_err(|e| DecodeError(e.to_string()))?;
        let Some(graph) = m.graph else {
            return bad("no graph in the model");
        };
        Ok(Model {
            ir_version: m.ir_version,
            opsets: m
                .opset_import
                .into_iter()
                .map(|o| (o.domain, o.version))
                .collect(),
            producer_name: m.producer_name,
            producer_version: m.producer_version,
            doc_string: m.doc_string,
            graph: ctx(GraphProto::from_pb(graph), || "graph".into())?,
        })
    }

    /// The opset version of the default (ai.onnx) domain.
    pub fn opset(&self) -> Option<i64> {
        self.opsets
            .iter()
            .find(|(d, _)| d.is_empty() || d == "ai.onnx")
            .map(|&(_, v)| v)
    }

    /// Encodes the model as a serialized `ModelProto`.
    pub fn encode(&self) -> Vec<u8> {
        use prost::Message;
        pb::ModelProto {
            ir_version: self.ir_version,
            producer_name: self.producer_name.clone(),
            producer_version: self.producer_version.clone(),
            doc_string: self.doc_string.clone(),
            graph: Some(self.graph.to_pb()),
            opset_import: self
                .opsets
                .iter()
                .map(|(domain, version)| pb::OperatorSetIdProto {
                    domain: domain.clone(),
                    version: *version,
                })
                .collect(),
        }
        .encode_to_vec()
    }
}

fn ctx<T>(r: R<T>, what: impl FnOnce() -> String) -> R<T> {
    r.map_err(|e| DecodeError(format!("{}: {}", what(), e.0)))
}

impl GraphProto {
    fn from_pb(g: pb::GraphProto) -> R<GraphProto> {
        if !g.sparse_initializer.is_empty() {
            return bad("sparse initializers are not supported");
        }
        let nodes = g
            .node
            .into_iter()
            .enumerate()
            .map(|(k, n)| ctx(Node::from_pb(n), || format!("node {k}")))
            .collect::<R<_>>()?;
        Ok(GraphProto {
            name: g.name,
            nodes,
            initializers: g
                .initializer
                .into_iter()
                .map(TensorProto::from_pb)
                .collect(),
            inputs: g.input.into_iter().map(ValueInfo::from_pb).collect(),
            outputs: g.output.into_iter().map(ValueInfo::from_pb).collect(),
        })
    }

    fn to_pb(&self) -> pb::GraphProto {
        pb::GraphProto {
            node: self.nodes.iter().map(Node::to_pb).collect(),
            name: self.name.clone(),
            initializer: self.initializers.iter().map(TensorProto::to_pb).collect(),
            input: self.inputs.iter().map(ValueInfo::to_pb).collect(),
            output: self.outputs.iter().map(ValueInfo::to_pb).collect(),
            sparse_initializer: Vec::new(),
        }
    }
}

impl Node {
    fn from_pb(n: pb::NodeProto) -> R<Node> {
        Ok(Node {
            name: n.name,
            op_type: n.op_type,
            domain: n.domain,
            inputs: n.input,
            outputs: n.output,
            attributes: n
                .attribute
                .into_iter()
                .map(Attribute::from_pb)
                .collect::<R<_>>()?,
        })
    }

    fn to_pb(&self) -> pb::NodeProto {
        pb::NodeProto {
            input: self.inputs.clone(),
            output: self.outputs.clone(),
            name: self.name.clone(),
            op_type: self.op_type.clone(),
            attribute: self.attributes.iter().map(Attribute::to_pb).collect(),
            domain: self.domain.clone(),
        }
    }
}

impl Attribute {
    fn from_pb(a: pb::AttributeProto) -> R<Attribute> {
        let other = if a.g.is_some() || !a.graphs.is_empty() {
            Some("a graph")
        } else if !a.strings.is_empty() {
            Some("strings")
        } else if !a.tensors.is_empty() {
            Some("tensors")
        } else {
            None
        };
        // The `type` field decides; old files may omit it, then the field present does.
        let value = match a.r#type {
            1 => AttrValue::Float(a.f.unwrap_or(0.0)),
            2 => AttrValue::Int(a.i.unwrap_or(0)),
            3 => AttrValue::String(a.s.unwrap_or_default()),
            4 => match a.t {
                Some(t) => AttrValue::Tensor(TensorProto::from_pb(t)),
                None => return bad(format!("attribute {}: tensor missing", a.name)),
            },
            6 => AttrValue::Floats(a.floats),
            7 => AttrValue::Ints(a.ints),
            0 => {
                if let Some(v) = a.f {
                    AttrValue::Float(v)
                } else if let Some(v) = a.i {
                    AttrValue::Int(v)
                } else if let Some(v) = a.s {
                    AttrValue::String(v)
                } else if let Some(t) = a.t {
                    AttrValue::Tensor(TensorProto::from_pb(t))
                } else if !a.floats.is_empty() {
                    AttrValue::Floats(a.floats)
                } else if !a.ints.is_empty() {
                    AttrValue::Ints(a.ints)
                } else {
                    AttrValue::Unsupported(other.unwrap_or("an empty value"))
                }
            }
            5 | 10 => AttrValue::Unsupported("a graph"),
            8 => AttrValue::Unsupported("strings"),
            9 => AttrValue::Unsupported("tensors"),
            _ => AttrValue::Unsupported("a sparse tensor or type proto"),
        };
        Ok(Attribute {
            name: a.name,
            value,
        })
    }

    fn to_pb(&self) -> pb::AttributeProto {
        let mut a = pb::AttributeProto {
            name: self.name.clone(),
            ..Default::default()
        };
        match &self.value {
            AttrValue::Float(f) => (a.f, a.r#type) = (Some(*f), 1),
            AttrValue::Int(i) => (a.i, a.r#type) = (Some(*i), 2),
            AttrValue::String(s) => (a.s, a.r#type) = (Some(s.clone()), 3),
            AttrValue::Tensor(t) => (a.t, a.r#type) = (Some(t.to_pb()), 4),
            AttrValue::Floats(v) => (a.floats, a.r#type) = (v.clone(), 6),
            AttrValue::Ints(v) => (a.ints, a.r#type) = (v.clone(), 7),
            AttrValue::Unsupported(_) => {}
        }
        a
    }
}

impl TensorProto {
    fn from_pb(t: pb::TensorProto) -> TensorProto {
        TensorProto {
            name: t.name,
            dims: t.dims,
            data_type: t.data_type,
            float_data: t.float_data,
            int32_data: t.int32_data,
            int64_data: t.int64_data,
            double_data: t.double_data,
            raw_data: t.raw_data,
            external: t.data_location == 1,
            external_data: t
                .external_data
                .into_iter()
                .map(|e| (e.key, e.value))
                .collect(),
        }
    }

    fn to_pb(&self) -> pb::TensorProto {
        pb::TensorProto {
            dims: self.dims.clone(),
            data_type: self.data_type,
            float_data: self.float_data.clone(),
            int32_data: self.int32_data.clone(),
            int64_data: self.int64_data.clone(),
            name: self.name.clone(),
            raw_data: self.raw_data.clone(),
            double_data: self.double_data.clone(),
            external_data: self
                .external_data
                .iter()
                .map(|(key, value)| pb::StringStringEntryProto {
                    key: key.clone(),
                    value: value.clone(),
                })
                .collect(),
            data_location: i32::from(self.external),
        }
    }
}

impl ValueInfo {
    fn from_pb(v: pb::ValueInfoProto) -> ValueInfo {
        let tensor = v.r#type.and_then(|t| t.tensor_type);
        let (elem_type, shape) = match tensor {
            Some(t) => (
                t.elem_type.unwrap_or(0),
                t.shape.map(|s| {
                    s.dim
                        .into_iter()
                        .map(|d| match d.value {
                            Some(pb::DimValue::DimValue(n)) => Dim::Value(n),
                            Some(pb::DimValue::DimParam(p)) => Dim::Param(p),
                            None => Dim::Unknown,
                        })
                        .collect()
                }),
            ),
            None => (0, None),
        };
        ValueInfo {
            name: v.name,
            elem_type,
            shape,
        }
    }

    fn to_pb(&self) -> pb::ValueInfoProto {
        let shape = self.shape.as_ref().map(|dims| pb::TensorShapeProto {
            dim: dims
                .iter()
                .map(|d| pb::Dimension {
                    value: match d {
                        Dim::Value(v) => Some(pb::DimValue::DimValue(*v)),
                        Dim::Param(p) if !p.is_empty() => Some(pb::DimValue::DimParam(p.clone())),
                        Dim::Param(_) | Dim::Unknown => None,
                    },
                })
                .collect(),
        });
        pb::ValueInfoProto {
            name: self.name.clone(),
            r#type: Some(pb::TypeProto {
                tensor_type: Some(pb::TensorTypeProto {
                    elem_type: Some(self.elem_type),
                    shape,
                }),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_round_trips_through_the_wire_format() {
        let m = Model {
            ir_version: 8,
            opsets: vec![(String::new(), 17)],
            producer_name: "hint2".into(),
            producer_version: "0.1".into(),
            doc_string: String::new(),
            graph: GraphProto {
                name: "g".into(),
                nodes: vec![Node {
                    name: "fc".into(),
                    op_type: "Gemm".into(),
                    domain: String::new(),
                    inputs: vec!["x".into(), "w".into(), "b".into()],
                    outputs: vec!["y".into()],
                    attributes: vec![
                        Attribute {
                            name: "transB".into(),
                            value: AttrValue::Int(1),
                        },
                        Attribute {
                            name: "alpha".into(),
                            value: AttrValue::Float(0.5),
                        },
                        Attribute {
                            name: "axes".into(),
                            value: AttrValue::Ints(vec![-1, 300]),
                        },
                    ],
                }],
                initializers: vec![
                    TensorProto::from_f32("w", &[2, 3], &[1.0, -2.0, 3.5, 0.0, 1e-8, 7.0]),
                    TensorProto::from_i64("s", &[2], &[-1, 4]),
                ],
                inputs: vec![ValueInfo::float("x", &[None, Some(3)])],
                outputs: vec![ValueInfo::float("y", &[None, Some(2)])],
            },
        };
        let bytes = m.encode();
        let back = Model::decode(&bytes).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.graph.initializers[1].to_i64().unwrap(), vec![-1, 4]);
        // No truncation panics (most are errors; a cut at a field boundary may parse).
        for k in 0..bytes.len() {
            let _ = Model::decode(&bytes[..k]);
        }
    }
}
