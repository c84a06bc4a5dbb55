//! ONNX external data: tensors whose bytes live in a file beside the model
//! (`torch.onnx.export(..., dynamo=True)` writes the weights to
//! `NAME.onnx.data` by default). A tensor with `data_location` = EXTERNAL
//! carries `external_data` entries: `location` (a path relative to the
//! model's folder), `offset` and `length` in bytes (`checksum` is ignored).
//!
//! [`external_data`] validates every reference before anything is read, so a
//! caller can hash the data files and refuse bad ones before another runtime
//! opens them: the location must be relative, without `..`, and resolve
//! (after following symlinks) inside the model's folder to a regular file;
//! `length` must equal the tensor's element count × element size, and
//! `offset + length` must lie inside the file. Nothing is allocated from a
//! length that was not checked against the file's size, and the lengths of
//! all tensors together may not exceed the sizes of the files they read.
//! [`load_external_data`] then reads the bytes into the tensors.
//!
//! Cost: one `stat` per reference and one read of each referenced range.

use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Component, Path, PathBuf};

use super::error::NnError;
use super::onnx::{AttrValue, Model, TensorProto};

/// One validated external-data reference.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExternalRef {
    /// The tensor (initializer or `Constant` value) whose data it is.
    pub tensor: String,
    /// The `location` as written in the model (relative to its folder).
    pub location: String,
    /// The file, canonical (symlinks resolved; inside the model's folder).
    pub path: PathBuf,
    pub offset: u64,
    pub length: u64,
}

fn err<T>(t: &TensorProto, msg: impl std::fmt::Display) -> Result<T, NnError> {
    Err(NnError(format!("tensor `{}`: {msg}", t.name)))
}

/// Every tensor of the model (initializers, then `Constant` values) with
/// external data.
fn external_tensors(m: &Model) -> impl Iterator<Item = &TensorProto> {
    let consts = m.graph.nodes.iter().flat_map(|n| {
        n.attributes.iter().filter_map(|a| match &a.value {
            AttrValue::Tensor(t) => Some(t),
            _ => None,
        })
    });
    m.graph
        .initializers
        .iter()
        .chain(consts)
        .filter(|t| t.external)
}

/// Checks one `location` string: relative, no `..`, no root or drive prefix.
fn check_location(t: &TensorProto, loc: &str) -> Result<(), NnError> {
    if loc.is_empty() {
        return err(t, "external data without a `location`");
    }
    // Both separators: a file written on Windows may use backslashes.
    let absolute = loc.starts_with('/')
        || loc.starts_with('\\')
        || Path::new(loc).is_absolute()
        || loc.as_bytes().get(1) == Some(&b':');
    if absolute {
        return err(
            t,
            format!(
                "external data file `{loc}` is an absolute path (it must be relative to the model's folder)"
            ),
        );
    }
    let parent = loc.split(['/', '\\']).any(|c| c == "..")
        || Path::new(loc)
            .components()
            .any(|c| matches!(c, Component::ParentDir));
    if parent {
        return err(
            t,
            format!(
                "external data file `{loc}` contains `..` (it must stay inside the model's folder)"
            ),
        );
    }
    Ok(())
}

fn parse_u64(t: &TensorProto, key: &str, v: &str) -> Result<u64, NnError> {
    v.trim().parse::<u64>().or_else(|_| {
        err(
            t,
            format!("external data `{key}` = `{v}` is not a byte count"),
        )
    })
}

/// Validates every external-data reference of `model`, whose file lies in
/// `dir`, without reading any data. Errors name the tensor and the file.
pub fn external_data(model: &Model, dir: &Path) -> Result<Vec<ExternalRef>, NnError> {
    let root = dir
        .canonicalize()
        .map_err(|e| NnError(format!("the model's folder `{}`: {e}", dir.display())))?;
    let mut sizes: HashMap<PathBuf, u64> = HashMap::new();
    let mut out = Vec::new();
    for t in external_tensors(model) {
        let (mut loc, mut offset, mut length) = (None, 0u64, None);
        for (k, v) in &t.external_data {
            match k.as_str() {
                "location" => loc = Some(v.as_str()),
                "offset" => offset = parse_u64(t, k, v)?,
                "length" => length = Some(parse_u64(t, k, v)?),
                _ => {} // checksum, basepath: not used
            }
        }
        let loc = loc.unwrap_or("");
        check_location(t, loc)?;
        let joined = root.join(loc);
        let path = match joined.canonicalize() {
            Ok(p) => p,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return err(
                    t,
                    format!(
                        "external data file `{loc}` is missing (looked in `{}`)",
                        root.display()
                    ),
                );
            }
            Err(e) => return err(t, format!("external data file `{loc}`: {e}")),
        };
        if !path.starts_with(&root) {
            return err(
                t,
                format!(
                    "external data file `{loc}` resolves to `{}`, outside the model's folder `{}`",
                    path.display(),
                    root.display()
                ),
            );
        }
        let meta = std::fs::metadata(&path)
            .or_else(|e| err(t, format!("external data file `{loc}`: {e}")))?;
        if !meta.is_file() {
            return err(
                t,
                format!("external data file `{loc}` is not a regular file"),
            );
        }
        let size = meta.len();
        sizes.insert(path.clone(), size);
        let Some(elem) = TensorProto::elem_size(t.data_type) else {
            return err(t, format!("element type {} is not supported", t.data_type));
        };
        let want = t
            .numel()
            .and_then(|n| n.checked_mul(elem))
            .and_then(|b| u64::try_from(b).ok())
            .ok_or_else(|| NnError(format!("tensor `{}`: bad dims {:?}", t.name, t.dims)))?;
        let length = length.unwrap_or(want);
        if length != want {
            return err(
                t,
                format!(
                    "external data in `{loc}` has length {length} bytes, but dims {:?} need {want}",
                    t.dims
                ),
            );
        }
        if offset.checked_add(length).is_none_or(|end| end > size) {
            return err(
                t,
                format!(
                    "external data file `{loc}` is truncated: bytes {offset}..{} are needed, the file has {size}",
                    offset.saturating_add(length)
                ),
            );
        }
        out.push(ExternalRef {
            tensor: t.name.clone(),
            location: loc.to_string(),
            path,
            offset,
            length,
        });
    }
    let total: u64 = out.iter().map(|r| r.length).sum();
    let files: u64 = sizes.values().sum();
    if total > files {
        return Err(NnError(format!(
            "the external tensors take {total} bytes, more than their data files hold ({files} bytes)"
        )));
    }
    Ok(out)
}

/// Validates the external data of `model` (see [`external_data`]) and reads
/// it into the tensors, which become ordinary raw-data tensors. Returns the
/// references that were read.
pub fn load_external_data(model: &mut Model, dir: &Path) -> Result<Vec<ExternalRef>, NnError> {
    let refs = external_data(model, dir)?;
    // The same order as `external_tensors`: initializers, then node attributes.
    let mut next = refs.iter();
    let mut files: HashMap<PathBuf, File> = HashMap::new();
    let mut fill = |t: &mut TensorProto| -> Result<(), NnError> {
        if !t.external {
            return Ok(());
        }
        let r = next.next().expect("one reference per external tensor");
        let f = match files.get_mut(&r.path) {
            Some(f) => f,
            None => {
                let f = File::open(&r.path)
                    .or_else(|e| err(t, format!("external data file `{}`: {e}", r.location)))?;
                files.entry(r.path.clone()).or_insert(f)
            }
        };
        // The length was checked against the file's size above.
        let mut buf = vec![0u8; r.length as usize];
        f.seek(SeekFrom::Start(r.offset))
            .and_then(|_| f.read_exact(&mut buf))
            .or_else(|e| {
                err(
                    t,
                    format!("reading external data file `{}`: {e}", r.location),
                )
            })?;
        t.raw_data = buf;
        t.external = false;
        t.external_data.clear();
        Ok(())
    };
    for t in &mut model.graph.initializers {
        fill(t)?;
    }
    for n in &mut model.graph.nodes {
        for a in &mut n.attributes {
            if let AttrValue::Tensor(t) = &mut a.value {
                fill(t)?;
            }
        }
    }
    Ok(refs)
}
