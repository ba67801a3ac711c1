//! Conservative remap between meshes of the same domain: the moving mesh onto the uniform
//! output grid, a fine reference onto a run's grid.

/// Conservative remap of cell averages `h` on `nodes` onto the cells of `target` (node
/// positions): every target cell gets the integral of the piecewise-constant `h` over it,
/// divided by its width, so `Σ h Δx` is the same on both (where the target covers the mesh).
pub fn remap(nodes: &[f64], h: &[f64], target: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; target.len() - 1];
    let mut j = 0;
    for (o, v) in out.iter_mut().enumerate() {
        let (lo, hi) = (target[o], target[o + 1]);
        while j + 1 < nodes.len() - 1 && nodes[j + 1] <= lo {
            j += 1;
        }
        let mut k = j;
        let mut acc = 0.0;
        while k < h.len() && nodes[k] < hi {
            let overlap = nodes[k + 1].min(hi) - nodes[k].max(lo);
            if overlap > 0.0 {
                acc += h[k] * overlap;
            }
            k += 1;
        }
        *v = acc / (hi - lo);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remap_conserves_the_integral() {
        let nodes = [0.0, 0.3, 0.35, 1.2, 2.0];
        let h = [1.0, 5.0, 2.0, 0.5];
        let target: Vec<f64> = (0..=10).map(|k| 0.2 * k as f64).collect();
        let out = remap(&nodes, &h, &target);
        let a: f64 = h
            .iter()
            .zip(nodes.windows(2))
            .map(|(h, w)| h * (w[1] - w[0]))
            .sum();
        let b: f64 = out.iter().map(|v| v * 0.2).sum();
        assert!((a - b).abs() < 1e-14, "{a} {b}");
    }
}
