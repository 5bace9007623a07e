//! The little rigid-body geometry the URDF reader needs: placements from `xyz`/`rpy`, their
//! composition, and rigid-body inertias moved and summed exactly as Pinocchio does when it folds
//! fixed joints (`pinocchio::InertiaTpl::se3Action` and `operator+`).

/// A 3×3 matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];
/// A 3-vector.
pub type Vec3 = [f64; 3];

/// A rigid placement `parent_T_child`: `p_parent = rotation · p_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation matrix, row-major.
    pub rotation: Mat3,
    /// Translation of the child origin in parent axes.
    pub translation: Vec3,
}

impl Pose {
    /// The identity placement.
    pub const IDENTITY: Pose = Pose {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// The placement of a URDF `<origin xyz=".." rpy=".."/>`.
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Pose {
        Pose {
            rotation: rpy_to_rotation(rpy),
            translation: xyz,
        }
    }

    /// `self · other`: the placement of `other`'s child in `self`'s parent frame.
    pub fn compose(&self, other: &Pose) -> Pose {
        let t = mat_vec(&self.rotation, &other.translation);
        Pose {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: [
                t[0] + self.translation[0],
                t[1] + self.translation[1],
                t[2] + self.translation[2],
            ],
        }
    }
}

/// URDF roll–pitch–yaw to a rotation matrix, fixed axes x, then y, then z:
/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (URDF specification, as urdfdom and Pinocchio read it).
pub fn rpy_to_rotation([roll, pitch, yaw]: Vec3) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Matrix product `a · b`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// Matrix–vector product `a · v`.
pub fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

/// `r · m · rᵀ`, symmetrised (the rotated inertia tensor).
fn rotate_symmetric(r: &Mat3, m: &Mat3) -> Mat3 {
    let rm = mat_mul(r, m);
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let v = rm[i][0] * r[j][0] + rm[i][1] * r[j][1] + rm[i][2] * r[j][2];
            out[i][j] = v;
            out[j][i] = v;
        }
    }
    out
}

/// Whether a symmetric 3×3 matrix is positive definite (a Cholesky factorisation succeeds).
pub fn is_positive_definite(m: &Mat3) -> bool {
    let l00 = m[0][0];
    if l00.is_nan() || l00 <= 0.0 {
        return false;
    }
    let l00 = l00.sqrt();
    let l10 = m[1][0] / l00;
    let l20 = m[2][0] / l00;
    let d1 = m[1][1] - l10 * l10;
    if d1.is_nan() || d1 <= 0.0 {
        return false;
    }
    let l11 = d1.sqrt();
    let l21 = (m[2][1] - l20 * l10) / l11;
    let d2 = m[2][2] - l20 * l20 - l21 * l21;
    d2 > 0.0
}

/// A rigid-body inertia: mass, centre of mass, and rotational inertia about the centre of mass,
/// all in one frame's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass (kg·m²), symmetric.
    pub inertia: Mat3,
}

impl Inertia {
    /// No mass at all (the start of every body before its links are folded in).
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        com: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };

    /// The same body expressed in the parent frame of `pose` (Pinocchio's `se3Action`).
    pub fn transformed(&self, pose: &Pose) -> Inertia {
        let c = mat_vec(&pose.rotation, &self.com);
        Inertia {
            mass: self.mass,
            com: [
                pose.translation[0] + c[0],
                pose.translation[1] + c[1],
                pose.translation[2] + c[2],
            ],
            inertia: rotate_symmetric(&pose.rotation, &self.inertia),
        }
    }

    /// Two bodies rigidly joined, both given in the same frame: masses add, the centre of mass
    /// is the weighted mean, and the inertias are summed about it (parallel-axis theorem), in
    /// the operation order of Pinocchio's `InertiaTpl::operator+=`.
    pub fn combined(&self, other: &Inertia) -> Inertia {
        let mab = self.mass + other.mass;
        let mab_inv = 1.0 / mab.max(f64::EPSILON);
        let ab = [
            self.com[0] - other.com[0],
            self.com[1] - other.com[1],
            self.com[2] - other.com[2],
        ];
        let (wa, wb) = (self.mass * mab_inv, other.mass * mab_inv);
        let com = [
            self.com[0] * wa + wb * other.com[0],
            self.com[1] * wa + wb * other.com[1],
            self.com[2] * wa + wb * other.com[2],
        ];
        // alpha · skew(ab)² = alpha · (ab abᵀ − |ab|² 1); subtracting it adds the parallel-axis term.
        let alpha = self.mass * other.mass * mab_inv;
        let n2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
        let mut inertia = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let sq = ab[i] * ab[j] - if i == j { n2 } else { 0.0 };
                inertia[i][j] = (self.inertia[i][j] + other.inertia[i][j]) - alpha * sq;
            }
        }
        Inertia {
            mass: mab,
            com,
            inertia,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-14
    }

    #[test]
    fn rpy_matches_elementary_rotations() {
        // roll about x by 90°: y → z.
        let r = rpy_to_rotation([core::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        let y = mat_vec(&r, &[0.0, 1.0, 0.0]);
        assert!(close(y[0], 0.0) && close(y[1], 0.0) && close(y[2], 1.0));
        // yaw about z by 90°: x → y.
        let r = rpy_to_rotation([0.0, 0.0, core::f64::consts::FRAC_PI_2]);
        let x = mat_vec(&r, &[1.0, 0.0, 0.0]);
        assert!(close(x[0], 0.0) && close(x[1], 1.0) && close(x[2], 0.0));
        // Order: Rz(y)·Ry(p)·Rx(r) for a generic triple.
        let (ro, pi, ya) = (0.3, -0.7, 1.1);
        let rx = rpy_to_rotation([ro, 0.0, 0.0]);
        let ry = rpy_to_rotation([0.0, pi, 0.0]);
        let rz = rpy_to_rotation([0.0, 0.0, ya]);
        let expected = mat_mul(&rz, &mat_mul(&ry, &rx));
        let got = rpy_to_rotation([ro, pi, ya]);
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(got[i][j], expected[i][j]));
            }
        }
    }

    #[test]
    fn combined_inertia_is_parallel_axis_sum() {
        let point = |m: f64, c: Vec3| Inertia {
            mass: m,
            com: c,
            inertia: [[0.0; 3]; 3],
        };
        let y = point(1.0, [1.0, 0.0, 0.0]).combined(&point(3.0, [-1.0, 0.0, 0.0]));
        assert_eq!(y.mass, 4.0);
        assert!(close(y.com[0], -0.5));
        // About x = -0.5: 1·1.5² + 3·0.5² = 3 about the y and z axes, 0 about x.
        assert!(close(y.inertia[0][0], 0.0));
        assert!(close(y.inertia[1][1], 3.0));
        assert!(close(y.inertia[2][2], 3.0));
        assert!(close(Inertia::ZERO.combined(&y).inertia[1][1], 3.0));
    }

    #[test]
    fn transformed_moves_com_and_rotates_inertia() {
        let y = Inertia {
            mass: 2.0,
            com: [1.0, 0.0, 0.0],
            inertia: [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]],
        };
        let pose = Pose::from_xyz_rpy([0.0, 0.0, 1.0], [0.0, 0.0, core::f64::consts::FRAC_PI_2]);
        let t = y.transformed(&pose);
        assert!(close(t.com[0], 0.0) && close(t.com[1], 1.0) && close(t.com[2], 1.0));
        assert!(close(t.inertia[0][0], 2.0) && close(t.inertia[1][1], 1.0));
    }

    #[test]
    fn positive_definite_check() {
        assert!(is_positive_definite(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1e-9]
        ]));
        assert!(!is_positive_definite(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0]
        ]));
        assert!(!is_positive_definite(&[
            [1.0, 2.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 0.0, 1.0]
        ]));
        assert!(!is_positive_definite(&[
            [f64::NAN, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0]
        ]));
    }
}
