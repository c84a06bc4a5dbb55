//! AdamW (Loshchilov & Hutter, "Decoupled weight decay regularization",
//! ICLR 2019) over a graph's trainable parameters.

use super::graph::Graph;
use super::tensor::Tensor;

pub struct AdamW {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub weight_decay: f64,
    t: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

impl AdamW {
    pub fn new(g: &Graph, lr: f64, weight_decay: f64) -> AdamW {
        AdamW {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay,
            t: 0,
            m: g.params
                .iter()
                .map(|p| vec![0.0; p.tensor.numel()])
                .collect(),
            v: g.params
                .iter()
                .map(|p| vec![0.0; p.tensor.numel()])
                .collect(),
        }
    }

    /// One update of every parameter that has a gradient.
    pub fn step(&mut self, g: &mut Graph, grads: &[Option<Tensor>]) {
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let c1 = 1.0 - b1.powi(self.t as i32);
        let c2 = 1.0 - b2.powi(self.t as i32);
        for (j, p) in g.params.iter_mut().enumerate() {
            let Some(gr) = grads.get(j).and_then(Option::as_ref) else {
                continue;
            };
            let (m, v) = (&mut self.m[j], &mut self.v[j]);
            for i in 0..gr.numel() {
                let gi = f64::from(gr.data[i]);
                m[i] = (b1 * f64::from(m[i]) + (1.0 - b1) * gi) as f32;
                v[i] = (b2 * f64::from(v[i]) + (1.0 - b2) * gi * gi) as f32;
                let mh = f64::from(m[i]) / c1;
                let vh = f64::from(v[i]) / c2;
                let w = f64::from(p.tensor.data[i]);
                let w = w - self.lr * (mh / (vh.sqrt() + self.eps) + self.weight_decay * w);
                p.tensor.data[i] = w as f32;
            }
        }
    }
}
