//! Running a graph: forward (with a tape of every value) and reverse-mode
//! backward that computes only the gradients asked for — of chosen inputs
//! (guidance: d/d actions through a world model) and, for training, of the
//! trainable parameters.
//!
//! Cost: a forward is one pass over the steps; a backward with respect to the
//! inputs only skips every weight gradient, so it costs about one more forward
//! (two matrix products per layer instead of one, minus the weight product).

use super::graph::{Graph, NnError};
use super::ops;
use super::tensor::Tensor;

/// Every value of one forward run: the inputs, then the step outputs.
pub struct Tape {
    pub inputs: Vec<Tensor>,
    pub steps: Vec<Tensor>,
}

/// Gradients from [`Graph::backward`]: per input and per parameter
/// (`None` where not asked for or not reached).
pub struct Grads {
    pub inputs: Vec<Option<Tensor>>,
    pub params: Vec<Option<Tensor>>,
}

impl Graph {
    fn check_inputs(&self, inputs: &[Tensor]) -> Result<(), NnError> {
        if inputs.len() != self.inputs.len() {
            return Err(NnError(format!(
                "{} inputs given, the model has {}",
                inputs.len(),
                self.inputs.len()
            )));
        }
        for (t, p) in inputs.iter().zip(&self.inputs) {
            let ok = t.rank() == p.dims.len()
                && t.shape
                    .iter()
                    .zip(&p.dims)
                    .all(|(&d, e)| e.is_none_or(|e| e == d));
            if !ok {
                return Err(NnError(format!(
                    "input {p}: given a tensor of shape {:?}",
                    t.shape
                )));
            }
        }
        Ok(())
    }

    fn value<'a>(&'a self, tape: &'a Tape, slot: usize) -> &'a Tensor {
        let ni = self.inputs.len();
        let np = self.params.len();
        if slot < ni {
            &tape.inputs[slot]
        } else if slot < ni + np {
            &self.params[slot - ni].tensor
        } else {
            &tape.steps[slot - ni - np]
        }
    }

    /// Runs the graph and keeps every value.
    pub fn forward_tape(&self, inputs: Vec<Tensor>) -> Result<Tape, NnError> {
        self.check_inputs(&inputs)?;
        let mut tape = Tape {
            inputs,
            steps: Vec::with_capacity(self.steps.len()),
        };
        for s in &self.steps {
            let ins: Vec<&Tensor> = s.inputs.iter().map(|&i| self.value(&tape, i)).collect();
            let y = ops::forward(&s.op, &ins)
                .map_err(|e| NnError(format!("{} `{}`: {e}", s.op.op_type(), s.name)))?;
            tape.steps.push(y);
        }
        Ok(tape)
    }

    /// The output values of a tape, in output order.
    pub fn outputs<'a>(&'a self, tape: &'a Tape) -> Vec<&'a Tensor> {
        self.outputs
            .iter()
            .map(|(_, s)| self.value(tape, *s))
            .collect()
    }

    /// Runs the graph; returns its outputs.
    pub fn run(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError> {
        let tape = self.forward_tape(inputs)?;
        Ok(self.outputs(&tape).into_iter().cloned().collect())
    }

    /// Reverse mode: given the gradient of a scalar objective with respect to
    /// each output (`None`: the objective does not read it), the gradients
    /// with respect to the inputs marked in `want_inputs` and, if
    /// `want_params`, every trainable parameter.
    pub fn backward(
        &self,
        tape: &Tape,
        out_grads: Vec<Option<Tensor>>,
        want_inputs: &[bool],
        want_params: bool,
    ) -> Grads {
        let ni = self.inputs.len();
        let np = self.params.len();
        let n = ni + np + self.steps.len();
        // Which slots lie on a path from something we want a gradient for.
        let mut live = vec![false; n];
        for (i, &w) in want_inputs.iter().enumerate().take(ni) {
            live[i] = w;
        }
        if want_params {
            for (j, p) in self.params.iter().enumerate() {
                live[ni + j] = p.trainable;
            }
        }
        for (k, s) in self.steps.iter().enumerate() {
            live[ni + np + k] = s.inputs.iter().any(|&i| live[i]);
        }
        let mut grads: Vec<Option<Tensor>> = vec![None; n];
        for ((_, slot), g) in self.outputs.iter().zip(out_grads) {
            if let Some(g) = g {
                match grads[*slot].as_mut() {
                    Some(acc) => acc.add_assign(&g),
                    None => grads[*slot] = Some(g),
                }
            }
        }
        for k in (0..self.steps.len()).rev() {
            let slot = ni + np + k;
            if !live[slot] {
                continue;
            }
            let Some(g) = grads[slot].take() else {
                continue;
            };
            let s = &self.steps[k];
            let need: Vec<bool> = s.inputs.iter().map(|&i| live[i]).collect();
            let ins: Vec<&Tensor> = s.inputs.iter().map(|&i| self.value(tape, i)).collect();
            let gi = ops::backward(&s.op, &ins, &tape.steps[k], &g, &need);
            for (&i, gt) in s.inputs.iter().zip(gi) {
                if let Some(gt) = gt {
                    match grads[i].as_mut() {
                        Some(acc) => acc.add_assign(&gt),
                        None => grads[i] = Some(gt),
                    }
                }
            }
        }
        let mut it = grads.into_iter();
        let inputs: Vec<Option<Tensor>> = (0..ni)
            .map(|i| {
                let g = it.next().flatten();
                if want_inputs.get(i) == Some(&true) {
                    Some(g.unwrap_or_else(|| Tensor::zeros(&tape.inputs[i].shape)))
                } else {
                    None
                }
            })
            .collect();
        let params: Vec<Option<Tensor>> = (0..np)
            .map(|j| {
                let g = it.next().flatten();
                if want_params && self.params[j].trainable {
                    Some(g.unwrap_or_else(|| Tensor::zeros(&self.params[j].tensor.shape)))
                } else {
                    None
                }
            })
            .collect();
        Grads { inputs, params }
    }
}
