//! Smoothing of the junction pressure along the junction: each pass
//! replaces a node's value by `(1 − w) p + w · mean of its neighbours`,
//! the neighbours being the junction nodes within 1.6 node spacings (the
//! nearest ones on a uniform line or grid). A constant and, away from the
//! junction's ends, a linear profile pass unchanged; a mode of wavelength
//! λ on a line of spacing h is multiplied by `1 − w (1 − cos(2π h/λ))` per
//! pass, so panel-scale noise goes and long waves stay (nearly).

use super::config::JunctionConfig;
use crate::bem::Boundary;

/// Neighbour lists over the junction nodes, and the pass settings.
pub struct JunctionSmoothing {
    neighbours: Vec<Vec<usize>>,
    passes: u32,
    weight: f64,
    scratch: Vec<f64>,
}

impl JunctionSmoothing {
    /// Neighbours among `nodes` (indices into `boundary.nodes`), listed by
    /// position in `nodes`.
    pub fn new<const D: usize>(
        boundary: &Boundary<D>,
        nodes: &[usize],
        cfg: &JunctionConfig,
    ) -> Self {
        let neighbours = if cfg.smoothing_passes == 0 {
            Vec::new()
        } else {
            nodes
                .iter()
                .map(|&i| {
                    let a = &boundary.nodes[i];
                    let r = 1.6 * a.spacing;
                    nodes
                        .iter()
                        .enumerate()
                        .filter(|&(_, &j)| {
                            j != i && (boundary.nodes[j].position - a.position).norm() < r
                        })
                        .map(|(k, _)| k)
                        .collect()
                })
                .collect()
        };
        JunctionSmoothing {
            neighbours,
            passes: cfg.smoothing_passes,
            weight: cfg.smoothing_weight,
            scratch: Vec::new(),
        }
    }

    /// Smooths `values` (one per junction node) in place.
    pub fn apply(&mut self, values: &mut [f64]) {
        for _ in 0..self.passes {
            self.scratch.clear();
            self.scratch.extend_from_slice(values);
            for (k, v) in values.iter_mut().enumerate() {
                let nb = &self.neighbours[k];
                if nb.is_empty() {
                    continue;
                }
                let mean = nb.iter().map(|&j| self.scratch[j]).sum::<f64>() / nb.len() as f64;
                *v = (1.0 - self.weight) * self.scratch[k] + self.weight * mean;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bem::config::{BoundaryKind, FarFieldConfig};

    /// The junction of a 1 m × 0.25 m box with 0.05 m panels: 20 nodes.
    fn junction_nodes() -> (Boundary<2>, Vec<usize>) {
        let cfg: FarFieldConfig = ron::from_str(
            r#"(panel_size: 0.05,
                parts: [(name: "j", bc: Junction), (name: "w", bc: Wall)],
                shapes: [Box(lo: [0.0, 0.0], hi: [1.0, 0.25], part: "w",
                             faces: [(face: "top", part: "j")])])"#,
        )
        .expect("far field parses");
        let b = Boundary::<2>::from_config(&cfg).expect("box boundary");
        let nodes = b.nodes_of(BoundaryKind::Junction);
        (b, nodes)
    }

    fn smoothing(b: &Boundary<2>, nodes: &[usize], passes: u32) -> JunctionSmoothing {
        let cfg = JunctionConfig {
            smoothing_passes: passes,
            ..JunctionConfig::default()
        };
        JunctionSmoothing::new(b, nodes, &cfg)
    }

    #[test]
    fn constants_pass_and_the_panel_scale_mode_goes() {
        let (b, nodes) = junction_nodes();
        assert_eq!(nodes.len(), 20);
        let mut flat = vec![2.5; nodes.len()];
        smoothing(&b, &nodes, 3).apply(&mut flat);
        assert!(flat.iter().all(|v| (v - 2.5).abs() < 1e-12));
        // The shortest mode (wavelength two spacings): factor 1 − 2w = 0
        // per pass at w = 0.5 wherever a node has both neighbours.
        let mut zigzag: Vec<f64> = (0..nodes.len())
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        smoothing(&b, &nodes, 1).apply(&mut zigzag);
        for v in &zigzag[1..nodes.len() - 1] {
            assert!(v.abs() < 1e-12, "{v}");
        }
        // A long mode (wavelength 2 m over the 1 m junction, the standing
        // wave's) loses 1 − cos(2π h/λ) / 2 ≈ 0.06 % per pass.
        let x: Vec<f64> = nodes.iter().map(|&i| b.nodes[i].position[0]).collect();
        let k = std::f64::consts::PI;
        let mut wave: Vec<f64> = x.iter().map(|x| (k * x).cos()).collect();
        smoothing(&b, &nodes, 1).apply(&mut wave);
        let factor = 1.0 - 0.5 * (1.0 - (k * 0.05).cos());
        for (m, (v, x)) in wave
            .iter()
            .zip(&x)
            .enumerate()
            .skip(1)
            .take(nodes.len() - 2)
        {
            assert!((v - factor * (k * x).cos()).abs() < 1e-12, "node {m}");
        }
    }
}
