//! The standardised training matrix in the layout the E- and M-steps stream over.
//!
//! Samples are cut into blocks of [`BLOCK`] rows (the last one shorter); inside a block the
//! values are feature-major (`block[l·nb + i]` is feature `l` of the block's sample `i`), so the
//! inner loops run over samples with unit stride and vectorise without float reductions.

use gmlmpc_codegen::gmm_file::Scaling;

/// Samples per block.
pub const BLOCK: usize = 128;

/// Standardised samples in blocks (see the module docs).
#[derive(Clone, Debug)]
pub struct Samples {
    /// Dimension.
    pub d: usize,
    /// Number of samples.
    pub n: usize,
    /// `n · d` values in blocks.
    pub data: Vec<f64>,
}

impl Samples {
    /// Standardises `n × d` row-major `values` with `scaling` and lays them out in blocks.
    pub fn new(values: &[f64], d: usize, scaling: &Scaling) -> Self {
        let n = values.len() / d;
        let mut data = vec![0.0; n * d];
        for (b, chunk) in data.chunks_mut(BLOCK * d).enumerate() {
            let nb = chunk.len() / d;
            for i in 0..nb {
                let row = &values[(b * BLOCK + i) * d..][..d];
                for l in 0..d {
                    chunk[l * nb + i] = (row[l] - scaling.offset[l]) / scaling.scale[l];
                }
            }
        }
        Self { d, n, data }
    }

    /// The blocks, in order.
    pub fn blocks(&self) -> std::slice::Chunks<'_, f64> {
        self.data.chunks(BLOCK * self.d)
    }

    /// Sample `i` (standardised) as a vector, for seeding.
    pub fn row(&self, i: usize) -> Vec<f64> {
        let (b, r) = (i / BLOCK, i % BLOCK);
        let block = self.blocks().nth(b).unwrap_or_default();
        let nb = block.len() / self.d;
        (0..self.d).map(|l| block[l * nb + r]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_feature_major_and_rows_round_trip() {
        let (n, d) = (BLOCK + 5, 3);
        let values: Vec<f64> = (0..n * d).map(|v| v as f64).collect();
        let scaling = Scaling {
            offset: vec![1.0, 0.0, 0.0],
            scale: vec![1.0, 2.0, 1.0],
        };
        let s = Samples::new(&values, d, &scaling);
        assert_eq!(s.blocks().count(), 2);
        assert_eq!(s.blocks().nth(1).unwrap().len(), 5 * d);
        for i in [0, 7, BLOCK - 1, BLOCK, n - 1] {
            let want = [
                values[i * d] - 1.0,
                values[i * d + 1] / 2.0,
                values[i * d + 2],
            ];
            assert_eq!(s.row(i), want, "row {i}");
        }
    }
}
