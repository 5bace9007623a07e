//! `const` zeros of nalgebra's fixed-size types (nalgebra's `zeros()` is not `const`), so that
//! workspaces can be built at compile time, e.g. as a `static` on a microcontroller.

use nalgebra::{ArrayStorage, SMatrix, SVector};

/// The zero `R × C` matrix.
pub(crate) const fn matrix<const R: usize, const C: usize>() -> SMatrix<f64, R, C> {
    SMatrix::from_array_storage(ArrayStorage([[0.0; R]; C]))
}

/// The zero `R`-vector.
pub(crate) const fn vector<const R: usize>() -> SVector<f64, R> {
    matrix::<R, 1>()
}
