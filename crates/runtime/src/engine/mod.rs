//! The two engines a bundle's models run on, and the model that holds both.
//!
//! - [`onnxruntime`]: ONNX Runtime, the engine users already trust, for
//!   every forward pass (any operator ONNX Runtime supports: diffusion_policy's
//!   UNet and transformer, both PyTorch exporters).
//! - [`crate::nn`]: hint2's own interpreter, kept only as the gradient engine
//!   (reverse mode with respect to the inputs through the MLP world models:
//!   ∇ log J through f_hi, the safety VJP through f_lo).
//!
//! [`Model`] loads one ONNX file on ONNX Runtime and, where asked, on the
//! gradient engine too. **Invariant: a model's gradient engine has
//! reproduced ONNX Runtime's outputs on the dry-run batch**
//! ([`Model::check_engines`]); a model the gradient engine cannot run, or
//! runs differently, keeps the reason instead, and only the uses that need
//! gradients refuse it.
//!
//! Part of the runtime side: it imports nothing of the compiler.

pub mod onnxruntime;

use std::path::Path;

use crate::nn::{FrozenGraph, Graph, NnError, Tensor};
pub use onnxruntime::{OrtError, OrtModel, Provider, SessionOptions};

/// Something that maps input tensors (in a fixed order) to output tensors.
pub trait Forward {
    fn forward(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError>;
}

impl Forward for Graph {
    fn forward(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError> {
        self.run(inputs)
    }
}

/// Largest |a − b| / (1 + |b|) allowed between the gradient engine's and ONNX
/// Runtime's outputs on the dry run (f32 arithmetic in another order).
pub const ENGINE_TOLERANCE: f32 = 1e-4;

/// One ONNX model of a bundle, on ONNX Runtime and, where asked, on the
/// gradient engine; inputs and outputs in the contract's order.
#[derive(Debug)]
pub struct Model {
    pub ort: OrtModel,
    /// The contract's input names, in the order callers pass tensors.
    pub input_names: Vec<String>,
    /// The contract's output names, in the order results come back.
    pub output_names: Vec<String>,
    /// Where each contract output stands among ONNX Runtime's outputs
    /// (`None`: missing; the bundle loader reports it by name).
    output_index: Vec<Option<usize>>,
    /// The contract's output shapes (`None`: the batch), checked on every
    /// forward pass: a model whose outputs follow the batch in another way
    /// than the contract says fails with a message, never a wrong read.
    pub output_shapes: Vec<Vec<Option<usize>>>,
    /// The gradient engine's graph (inputs in the contract's order, weights
    /// packed once), or why there is none.
    pub grad: Result<FrozenGraph, String>,
}

impl Model {
    /// Opens `path` on ONNX Runtime, for the contract's inputs and outputs;
    /// the gradient engine is not loaded (`grad` says so until it is set).
    pub fn load(
        path: &Path,
        opts: SessionOptions,
        inputs: &[(&str, Vec<Option<usize>>)],
        outputs: &[(&str, Vec<Option<usize>>)],
    ) -> Result<Model, OrtError> {
        let ort = OrtModel::load(path, opts)?;
        let output_index = outputs
            .iter()
            .map(|(n, _)| ort.outputs.iter().position(|d| d.name == *n))
            .collect();
        Ok(Model {
            ort,
            input_names: inputs.iter().map(|(n, _)| n.to_string()).collect(),
            output_names: outputs.iter().map(|(n, _)| n.to_string()).collect(),
            output_index,
            output_shapes: outputs.iter().map(|(_, s)| s.clone()).collect(),
            grad: Err("not loaded for gradients".into()),
        })
    }

    /// Do outputs computed on a batch of `batch` have the contract's shapes?
    pub fn check_outputs(&self, batch: usize, outs: &[&Tensor]) -> Result<(), NnError> {
        for ((name, want), t) in self.output_names.iter().zip(&self.output_shapes).zip(outs) {
            let want: Vec<usize> = want.iter().map(|d| d.unwrap_or(batch)).collect();
            if t.shape != want {
                return Err(NnError(format!(
                    "`{}`: output `{name}` has shape {:?} on a batch of {batch}; the contract needs {want:?}",
                    self.ort.path.display(),
                    t.shape
                )));
            }
        }
        Ok(())
    }

    /// The gradient engine's graph, or an error saying why there is none.
    pub fn graph(&self) -> Result<&FrozenGraph, NnError> {
        self.grad.as_ref().map_err(|why| {
            NnError(format!(
                "`{}` cannot be used for gradients: {why}",
                self.ort.path.display()
            ))
        })
    }

    /// Runs the dry-run batch on ONNX Runtime (its outputs are returned) and
    /// on the gradient engine, if any; where the two differ by more than
    /// [`ENGINE_TOLERANCE`], the gradient engine is dropped with the reason.
    pub fn check_engines(&mut self, probe: &[Tensor]) -> Result<Vec<Tensor>, NnError> {
        let want = self.forward(probe.to_vec())?;
        if let Ok(g) = &self.grad {
            let verdict = match g.run(probe.to_vec()) {
                Err(e) => Err(format!("the gradient engine failed on the test batch: {e}")),
                Ok(got) => {
                    // The graph's outputs by the contract's names.
                    let by_name: Option<Vec<Tensor>> = self
                        .output_names
                        .iter()
                        .map(|n| g.output_index(n).map(|k| got[k].clone()))
                        .collect();
                    match by_name {
                        None => {
                            Err("the gradient engine does not see the contract's outputs".into())
                        }
                        Some(got) => compare(&self.output_names, &got, &want),
                    }
                }
            };
            if let Err(why) = verdict {
                self.grad = Err(why);
            }
        }
        Ok(want)
    }
}

impl Forward for Model {
    /// ONNX Runtime, inputs and outputs in the contract's order.
    fn forward(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError> {
        let feeds: Vec<(&str, &Tensor)> = self
            .input_names
            .iter()
            .map(String::as_str)
            .zip(inputs.iter())
            .collect();
        let out = self
            .ort
            .run_named(&feeds)
            .map_err(|e| NnError(format!("`{}`: {e}", self.ort.path.display())))?;
        let batch = inputs
            .first()
            .and_then(|t| t.shape.first())
            .copied()
            .unwrap_or(1);
        let res = self
            .output_names
            .iter()
            .zip(&self.output_index)
            .map(|(n, k)| {
                k.map(|k| out[k].clone())
                    .ok_or_else(|| NnError(format!("the model has no output `{n}`")))
            })
            .collect::<Result<Vec<Tensor>, NnError>>()?;
        self.check_outputs(batch, &res.iter().collect::<Vec<_>>())?;
        Ok(res)
    }
}

/// Do two engines' outputs agree within [`ENGINE_TOLERANCE`]?
fn compare(names: &[String], got: &[Tensor], want: &[Tensor]) -> Result<(), String> {
    for ((n, g), w) in names.iter().zip(got).zip(want) {
        if g.shape != w.shape {
            return Err(format!(
                "the gradient engine gives output `{n}` the shape {:?}, ONNX Runtime {:?}",
                g.shape, w.shape
            ));
        }
        let worst = g
            .data
            .iter()
            .zip(&w.data)
            .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
            .fold(
                0f32,
                |m, d| if d.is_nan() { f32::INFINITY } else { m.max(d) },
            );
        if worst > ENGINE_TOLERANCE {
            return Err(format!(
                "the gradient engine's output `{n}` differs from ONNX Runtime's by {worst:.2e} \
                 (relative; more than {ENGINE_TOLERANCE:.0e}) on the test batch: a hint2 bug, please report it"
            ));
        }
    }
    Ok(())
}
