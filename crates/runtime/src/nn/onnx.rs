//! The subset of ONNX's protobuf messages that hint2 reads and writes
//! (`onnx.proto`, IR version 8: ModelProto, GraphProto, NodeProto,
//! AttributeProto, TensorProto, ValueInfoProto with tensor types), with a
//! hand-written protobuf wire-format decoder and encoder.
//!
//! Decoding never panics: every length is checked against the buffer, and
//! nesting is bounded (a graph attribute inside a node is skipped, not
//! descended). Unknown fields are skipped, as protobuf requires. Field numbers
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

// ---------------------------------------------------------------- decoding

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn new(buf: &'a [u8]) -> Reader<'a> {
        Reader { buf, pos: 0 }
    }

    fn done(&self) -> bool {
        self.pos >= self.buf.len()
    }

    fn varint(&mut self) -> R<u64> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let Some(&b) = self.buf.get(self.pos) else {
                return bad("truncated varint");
            };
            self.pos += 1;
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        bad("varint longer than 10 bytes")
    }

    fn key(&mut self) -> R<(u32, u8)> {
        let k = self.varint()?;
        let field = (k >> 3) as u32;
        if field == 0 {
            return bad("field number 0");
        }
        Ok((field, (k & 7) as u8))
    }

    fn take(&mut self, n: usize) -> R<&'a [u8]> {
        if n > self.buf.len() - self.pos {
            return bad(format!(
                "a field of {n} bytes runs past the end ({} left)",
                self.buf.len() - self.pos
            ));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn bytes(&mut self) -> R<&'a [u8]> {
        let n = self.varint()?;
        let n = usize::try_from(n).map_err(|_| DecodeError("length too large".into()))?;
        self.take(n)
    }

    fn fixed32(&mut self) -> R<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn fixed64(&mut self) -> R<u64> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    fn skip(&mut self, wire: u8) -> R<()> {
        match wire {
            0 => self.varint().map(|_| ()),
            1 => self.take(8).map(|_| ()),
            2 => self.bytes().map(|_| ()),
            5 => self.take(4).map(|_| ()),
            w => bad(format!("unsupported wire type {w}")),
        }
    }

    fn string(&mut self) -> R<String> {
        let b = self.bytes()?;
        String::from_utf8(b.to_vec()).map_err(|_| DecodeError("a string is not UTF-8".into()))
    }
}

fn expect_wire(field: &str, got: u8, want: u8) -> R<()> {
    if got == want {
        Ok(())
    } else {
        bad(format!("field {field}: wire type {got}, expected {want}"))
    }
}

/// Repeated int64 (packed or not).
fn ints(r: &mut Reader<'_>, wire: u8, out: &mut Vec<i64>) -> R<()> {
    if wire == 2 {
        let mut p = Reader::new(r.bytes()?);
        while !p.done() {
            out.push(p.varint()? as i64);
        }
    } else {
        expect_wire("ints", wire, 0)?;
        out.push(r.varint()? as i64);
    }
    Ok(())
}

/// Repeated float (packed or not).
fn floats(r: &mut Reader<'_>, wire: u8, out: &mut Vec<f32>) -> R<()> {
    if wire == 2 {
        let b = r.bytes()?;
        if b.len() % 4 != 0 {
            return bad("packed floats: length not a multiple of 4");
        }
        out.extend(
            b.chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
        );
    } else {
        expect_wire("floats", wire, 5)?;
        out.push(f32::from_bits(r.fixed32()?));
    }
    Ok(())
}

fn doubles(r: &mut Reader<'_>, wire: u8, out: &mut Vec<f64>) -> R<()> {
    if wire == 2 {
        let b = r.bytes()?;
        if b.len() % 8 != 0 {
            return bad("packed doubles: length not a multiple of 8");
        }
        out.extend(b.chunks_exact(8).map(|c| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            f64::from_le_bytes(a)
        }));
    } else {
        expect_wire("doubles", wire, 1)?;
        out.push(f64::from_bits(r.fixed64()?));
    }
    Ok(())
}

fn ctx<T>(r: R<T>, what: impl FnOnce() -> String) -> R<T> {
    r.map_err(|e| DecodeError(format!("{}: {}", what(), e.0)))
}

impl Model {
    /// Decodes a serialized `ModelProto`.
    pub fn decode(buf: &[u8]) -> R<Model> {
        let mut r = Reader::new(buf);
        let mut m = Model::default();
        let mut graph = None;
        while !r.done() {
            let (f, w) = r.key()?;
            match f {
                1 => {
                    expect_wire("ir_version", w, 0)?;
                    m.ir_version = r.varint()? as i64;
                }
                2 if w == 2 => m.producer_name = r.string()?,
                3 if w == 2 => m.producer_version = r.string()?,
                6 if w == 2 => m.doc_string = r.string()?,
                7 => {
                    expect_wire("graph", w, 2)?;
                    graph = Some(ctx(GraphProto::decode(r.bytes()?), || "graph".into())?);
                }
                8 => {
                    expect_wire("opset_import", w, 2)?;
                    let mut o = Reader::new(r.bytes()?);
                    let (mut domain, mut version) = (String::new(), 0i64);
                    while !o.done() {
                        let (f, w) = o.key()?;
                        match (f, w) {
                            (1, 2) => domain = o.string()?,
                            (2, 0) => version = o.varint()? as i64,
                            (_, w) => o.skip(w)?,
                        }
                    }
                    m.opsets.push((domain, version));
                }
                _ => r.skip(w)?,
            }
        }
        match graph {
            Some(g) => m.graph = g,
            None => return bad("no graph in the model"),
        }
        Ok(m)
    }

    /// The opset version of the default (ai.onnx) domain.
    pub fn opset(&self) -> Option<i64> {
        self.opsets
            .iter()
            .find(|(d, _)| d.is_empty() || d == "ai.onnx")
            .map(|&(_, v)| v)
    }
}

impl GraphProto {
    fn decode(buf: &[u8]) -> R<GraphProto> {
        let mut r = Reader::new(buf);
        let mut g = GraphProto::default();
        while !r.done() {
            let (f, w) = r.key()?;
            match (f, w) {
                (1, 2) => {
                    let k = g.nodes.len();
                    g.nodes
                        .push(ctx(Node::decode(r.bytes()?), || format!("node {k}"))?);
                }
                (2, 2) => g.name = r.string()?,
                (5, 2) => {
                    let k = g.initializers.len();
                    g.initializers
                        .push(ctx(TensorProto::decode(r.bytes()?), || {
                            format!("initializer {k}")
                        })?);
                }
                (11, 2) => g.inputs.push(ValueInfo::decode(r.bytes()?)?),
                (12, 2) => g.outputs.push(ValueInfo::decode(r.bytes()?)?),
                (15, 2) => return bad("sparse initializers are not supported"),
                (_, w) => r.skip(w)?,
            }
        }
        Ok(g)
    }
}

impl Node {
    fn decode(buf: &[u8]) -> R<Node> {
        let mut r = Reader::new(buf);
        let mut n = Node::default();
        while !r.done() {
            let (f, w) = r.key()?;
            match (f, w) {
                (1, 2) => n.inputs.push(r.string()?),
                (2, 2) => n.outputs.push(r.string()?),
                (3, 2) => n.name = r.string()?,
                (4, 2) => n.op_type = r.string()?,
                (5, 2) => n.attributes.push(Attribute::decode(r.bytes()?)?),
                (7, 2) => n.domain = r.string()?,
                (_, w) => r.skip(w)?,
            }
        }
        Ok(n)
    }
}

impl Attribute {
    fn decode(buf: &[u8]) -> R<Attribute> {
        let mut r = Reader::new(buf);
        let mut name = String::new();
        let mut kind = 0u64;
        let (mut f32v, mut i64v, mut s, mut t) = (None, None, None, None);
        let (mut fl, mut il) = (Vec::new(), Vec::new());
        let mut other = None;
        while !r.done() {
            let (f, w) = r.key()?;
            match (f, w) {
                (1, 2) => name = r.string()?,
                (2, 5) => f32v = Some(f32::from_bits(r.fixed32()?)),
                (3, 0) => i64v = Some(r.varint()? as i64),
                (4, 2) => s = Some(r.bytes()?.to_vec()),
                (5, 2) => t = Some(TensorProto::decode(r.bytes()?)?),
                (6, 2) | (11, 2) => {
                    r.skip(2)?;
                    other = Some("a graph");
                }
                (7, w) => floats(&mut r, w, &mut fl)?,
                (8, w) => ints(&mut r, w, &mut il)?,
                (9, 2) => {
                    r.skip(2)?;
                    other = Some("strings");
                }
                (10, 2) => {
                    r.skip(2)?;
                    other = Some("tensors");
                }
                (20, 0) => kind = r.varint()?,
                (_, w) => r.skip(w)?,
            }
        }
        // The `type` field decides; old files may omit it, then the field present does.
        let value = match kind {
            1 => AttrValue::Float(f32v.unwrap_or(0.0)),
            2 => AttrValue::Int(i64v.unwrap_or(0)),
            3 => AttrValue::String(s.unwrap_or_default()),
            4 => match t {
                Some(t) => AttrValue::Tensor(t),
                None => return bad(format!("attribute {name}: tensor missing")),
            },
            6 => AttrValue::Floats(fl),
            7 => AttrValue::Ints(il),
            0 => {
                if let Some(v) = f32v {
                    AttrValue::Float(v)
                } else if let Some(v) = i64v {
                    AttrValue::Int(v)
                } else if let Some(v) = s {
                    AttrValue::String(v)
                } else if let Some(t) = t {
                    AttrValue::Tensor(t)
                } else if !fl.is_empty() {
                    AttrValue::Floats(fl)
                } else if !il.is_empty() {
                    AttrValue::Ints(il)
                } else {
                    AttrValue::Unsupported(other.unwrap_or("an empty value"))
                }
            }
            5 | 10 => AttrValue::Unsupported("a graph"),
            8 => AttrValue::Unsupported("strings"),
            9 => AttrValue::Unsupported("tensors"),
            _ => AttrValue::Unsupported("a sparse tensor or type proto"),
        };
        Ok(Attribute { name, value })
    }
}

impl TensorProto {
    fn decode(buf: &[u8]) -> R<TensorProto> {
        let mut r = Reader::new(buf);
        let mut t = TensorProto::default();
        while !r.done() {
            let (f, w) = r.key()?;
            match (f, w) {
                (1, w) => ints(&mut r, w, &mut t.dims)?,
                (2, 0) => t.data_type = r.varint()? as i32,
                (4, w) => floats(&mut r, w, &mut t.float_data)?,
                (5, w) => {
                    let mut v = Vec::new();
                    ints(&mut r, w, &mut v)?;
                    t.int32_data.extend(v.into_iter().map(|x| x as i32));
                }
                (7, w) => ints(&mut r, w, &mut t.int64_data)?,
                (8, 2) => t.name = r.string()?,
                (9, 2) => t.raw_data = r.bytes()?.to_vec(),
                (10, w) => doubles(&mut r, w, &mut t.double_data)?,
                (13, 2) => {
                    // StringStringEntryProto: key = 1, value = 2.
                    let mut e = Reader::new(r.bytes()?);
                    let (mut k, mut v) = (String::new(), String::new());
                    while !e.done() {
                        let (f, w) = e.key()?;
                        match (f, w) {
                            (1, 2) => k = e.string()?,
                            (2, 2) => v = e.string()?,
                            (_, w) => e.skip(w)?,
                        }
                    }
                    t.external_data.push((k, v));
                }
                (14, 0) => t.external = r.varint()? == 1,
                (_, w) => r.skip(w)?,
            }
        }
        Ok(t)
    }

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
    fn decode(buf: &[u8]) -> R<ValueInfo> {
        let mut r = Reader::new(buf);
        let mut v = ValueInfo::default();
        while !r.done() {
            let (f, w) = r.key()?;
            match (f, w) {
                (1, 2) => v.name = r.string()?,
                (2, 2) => {
                    // TypeProto: field 1 = tensor_type.
                    let mut t = Reader::new(r.bytes()?);
                    while !t.done() {
                        let (f, w) = t.key()?;
                        if (f, w) != (1, 2) {
                            t.skip(w)?;
                            continue;
                        }
                        let mut tt = Reader::new(t.bytes()?);
                        while !tt.done() {
                            let (f, w) = tt.key()?;
                            match (f, w) {
                                (1, 0) => v.elem_type = tt.varint()? as i32,
                                (2, 2) => {
                                    let mut dims = Vec::new();
                                    let mut s = Reader::new(tt.bytes()?);
                                    while !s.done() {
                                        let (f, w) = s.key()?;
                                        if (f, w) != (1, 2) {
                                            s.skip(w)?;
                                            continue;
                                        }
                                        let mut d = Reader::new(s.bytes()?);
                                        let mut dim = Dim::Unknown;
                                        while !d.done() {
                                            let (f, w) = d.key()?;
                                            match (f, w) {
                                                (1, 0) => dim = Dim::Value(d.varint()? as i64),
                                                (2, 2) => dim = Dim::Param(d.string()?),
                                                (_, w) => d.skip(w)?,
                                            }
                                        }
                                        dims.push(dim);
                                    }
                                    v.shape = Some(dims);
                                }
                                (_, w) => tt.skip(w)?,
                            }
                        }
                    }
                }
                (_, w) => r.skip(w)?,
            }
        }
        Ok(v)
    }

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

// ---------------------------------------------------------------- encoding

#[derive(Default)]
struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn varint(&mut self, mut v: u64) {
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.buf.push(b);
                return;
            }
            self.buf.push(b | 0x80);
        }
    }

    fn key(&mut self, field: u32, wire: u8) {
        self.varint(u64::from(field) << 3 | u64::from(wire));
    }

    fn int(&mut self, field: u32, v: i64) {
        self.key(field, 0);
        self.varint(v as u64);
    }

    fn bytes(&mut self, field: u32, b: &[u8]) {
        self.key(field, 2);
        self.varint(b.len() as u64);
        self.buf.extend_from_slice(b);
    }

    fn string(&mut self, field: u32, s: &str) {
        if !s.is_empty() {
            self.bytes(field, s.as_bytes());
        }
    }

    fn message(&mut self, field: u32, w: Writer) {
        self.bytes(field, &w.buf);
    }

    fn packed_ints(&mut self, field: u32, v: &[i64]) {
        if v.is_empty() {
            return;
        }
        let mut p = Writer::default();
        for &x in v {
            p.varint(x as u64);
        }
        self.bytes(field, &p.buf);
    }
}

impl Model {
    /// Encodes the model as a serialized `ModelProto`.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.int(1, self.ir_version);
        w.string(2, &self.producer_name);
        w.string(3, &self.producer_version);
        w.string(6, &self.doc_string);
        w.message(7, self.graph.encode());
        for (domain, version) in &self.opsets {
            let mut o = Writer::default();
            o.string(1, domain);
            o.int(2, *version);
            w.message(8, o);
        }
        w.buf
    }
}

impl GraphProto {
    fn encode(&self) -> Writer {
        let mut w = Writer::default();
        for n in &self.nodes {
            w.message(1, n.encode());
        }
        w.string(2, &self.name);
        for t in &self.initializers {
            w.message(5, t.encode());
        }
        for v in &self.inputs {
            w.message(11, v.encode());
        }
        for v in &self.outputs {
            w.message(12, v.encode());
        }
        w
    }
}

impl Node {
    fn encode(&self) -> Writer {
        let mut w = Writer::default();
        for i in &self.inputs {
            w.bytes(1, i.as_bytes());
        }
        for o in &self.outputs {
            w.bytes(2, o.as_bytes());
        }
        w.string(3, &self.name);
        w.string(4, &self.op_type);
        for a in &self.attributes {
            w.message(5, a.encode());
        }
        w.string(7, &self.domain);
        w
    }
}

impl Attribute {
    fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.string(1, &self.name);
        match &self.value {
            AttrValue::Float(f) => {
                w.key(2, 5);
                w.buf.extend_from_slice(&f.to_le_bytes());
                w.int(20, 1);
            }
            AttrValue::Int(i) => {
                w.int(3, *i);
                w.int(20, 2);
            }
            AttrValue::String(s) => {
                w.bytes(4, s);
                w.int(20, 3);
            }
            AttrValue::Tensor(t) => {
                w.message(5, t.encode());
                w.int(20, 4);
            }
            AttrValue::Floats(v) => {
                let b: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
                w.bytes(7, &b);
                w.int(20, 6);
            }
            AttrValue::Ints(v) => {
                w.packed_ints(8, v);
                w.int(20, 7);
            }
            AttrValue::Unsupported(_) => {}
        }
        w
    }
}

impl TensorProto {
    fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.packed_ints(1, &self.dims);
        w.int(2, i64::from(self.data_type));
        if !self.float_data.is_empty() {
            let b: Vec<u8> = self
                .float_data
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect();
            w.bytes(4, &b);
        }
        w.packed_ints(7, &self.int64_data);
        w.string(8, &self.name);
        if !self.raw_data.is_empty() {
            w.bytes(9, &self.raw_data);
        }
        for (k, v) in &self.external_data {
            let mut e = Writer::default();
            e.string(1, k);
            e.string(2, v);
            w.message(13, e);
        }
        if self.external {
            w.int(14, 1);
        }
        w
    }
}

impl ValueInfo {
    fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.string(1, &self.name);
        let mut tt = Writer::default();
        tt.int(1, i64::from(self.elem_type));
        if let Some(dims) = &self.shape {
            let mut s = Writer::default();
            for d in dims {
                let mut dw = Writer::default();
                match d {
                    Dim::Value(v) => dw.int(1, *v),
                    Dim::Param(p) => dw.string(2, p),
                    Dim::Unknown => {}
                }
                s.message(1, dw);
            }
            tt.message(2, s);
        }
        let mut t = Writer::default();
        t.message(1, tt);
        w.message(2, t);
        w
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
