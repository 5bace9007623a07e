//! The task errors `e_x` of the paper's section II-B, which the mixtures are trained on and the
//! estimators observe: the end-effector pose and twist errors and the base pose and twist
//! errors, desired minus actual, in a fixed layout of [`E_X_LEN`] columns named by
//! [`E_X_NAMES`]; and [`ErrorColumns`], the const-generic choice of the `EX` columns a set of
//! mixtures uses (only the dimensions that vary in its task, so no constant columns).

use nalgebra::SVector;

use crate::contact::TrackingErrors;

/// Length of the full task-error layout.
pub const E_X_LEN: usize = 18;

/// The column names of the full layout, in order (the CSV header of a dataset):
///
/// - `ee_px … ee_pz`, `ee_rx … ee_rz`: the end-effector pose error `[p_d − p; log3(R_d Rᵀ)]`
///   (m, rad), world axes;
/// - `ee_vx … ee_vz`, `ee_wx … ee_wz`: the end-effector twist error `ν_d − ν` (m/s, rad/s),
///   LOCAL_WORLD_ALIGNED;
/// - `base_x, base_y, base_yaw`: the base pose error `q_d − q` of the planar base joints (m,
///   rad; yaw wrapped into `[−π, π]`);
/// - `base_vx, base_vy, base_wz`: the base twist error `v_d − v` of those joints (m/s,
///   rad/s).
pub const E_X_NAMES: [&str; E_X_LEN] = [
    "ee_px", "ee_py", "ee_pz", "ee_rx", "ee_ry", "ee_rz", "ee_vx", "ee_vy", "ee_vz", "ee_wx",
    "ee_wy", "ee_wz", "base_x", "base_y", "base_yaw", "base_vx", "base_vy", "base_wz",
];

/// The full task errors of one tick, in the layout of [`E_X_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskErrors(pub [f64; E_X_LEN]);

impl TaskErrors {
    /// All zero (on the reference).
    pub const ZERO: TaskErrors = TaskErrors([0.0; E_X_LEN]);

    /// The errors from the end-effector errors and the desired and actual joint state, whose
    /// first three joints are the planar base (x, y, yaw).
    pub fn new<const NV: usize>(
        ee: &TrackingErrors,
        q_d: &SVector<f64, NV>,
        v_d: &SVector<f64, NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
    ) -> Self {
        const { assert!(NV >= 3, "the first three joints are the planar base") };
        let mut e = [0.0; E_X_LEN];
        e[..6].copy_from_slice(ee.pose.as_slice());
        e[6..12].copy_from_slice(ee.twist.as_slice());
        for i in 0..3 {
            e[12 + i] = q_d[i] - q[i];
            e[15 + i] = v_d[i] - v[i];
        }
        e[14] = libm::remainder(e[14], 2.0 * core::f64::consts::PI);
        TaskErrors(e)
    }
}

/// Which `EX` columns of the full layout a set of mixtures is over, in the mixtures' order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ErrorColumns<const EX: usize>([usize; EX]);

/// A column index past the layout, or used twice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidColumns;

impl ErrorColumns<E_X_LEN> {
    /// Every column, in layout order.
    pub const ALL: ErrorColumns<E_X_LEN> =
        ErrorColumns([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]);
}

impl<const EX: usize> ErrorColumns<EX> {
    /// Column 0 `EX` times: what a blank controller holds until it is configured, never used
    /// to select (and no valid choice for `EX > 1`).
    pub(crate) const PLACEHOLDER: Self = ErrorColumns([0; EX]);

    /// The columns `indices` of the full layout (each below [`E_X_LEN`], none twice).
    ///
    /// ```
    /// use gmlmpc_core::controller::{E_X_NAMES, ErrorColumns};
    /// // The end-effector position error and the base velocity error.
    /// let columns = ErrorColumns::new([0, 1, 2, 15, 16, 17]).unwrap();
    /// assert_eq!(columns.names(), ["ee_px", "ee_py", "ee_pz", "base_vx", "base_vy", "base_wz"]);
    /// assert!(ErrorColumns::new([0, 0]).is_err());
    /// # let _ = E_X_NAMES;
    /// ```
    pub const fn new(indices: [usize; EX]) -> Result<Self, InvalidColumns> {
        let mut i = 0;
        while i < EX {
            if indices[i] >= E_X_LEN {
                return Err(InvalidColumns);
            }
            let mut j = 0;
            while j < i {
                if indices[j] == indices[i] {
                    return Err(InvalidColumns);
                }
                j += 1;
            }
            i += 1;
        }
        Ok(ErrorColumns(indices))
    }

    /// The column indices.
    pub const fn indices(&self) -> &[usize; EX] {
        &self.0
    }

    /// The names of the columns (from [`E_X_NAMES`]).
    pub fn names(&self) -> [&'static str; EX] {
        core::array::from_fn(|i| E_X_NAMES[self.0[i] % E_X_LEN])
    }

    /// The selected entries of `errors`.
    pub fn select(&self, errors: &TaskErrors) -> [f64; EX] {
        // Indices are below E_X_LEN by construction; the modulo only spares a panic path.
        core::array::from_fn(|i| errors.0[self.0[i] % E_X_LEN])
    }
}
