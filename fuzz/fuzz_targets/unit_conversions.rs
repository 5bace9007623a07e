//! Joint scalings and conversions from arbitrary bit patterns (NaN, infinities, subnormals,
//! huge and tiny values): construction either fails with a named parameter or yields finite
//! SI values for every integer, and conversions towards the drive never panic and refuse every
//! non-finite input.
#![no_main]

use gmlmpc_canopen::units::{Axis, JointScaling, ScalingParams, UnitsError};
use libfuzzer_sys::fuzz_target;

fn f64_at(input: &[u8], i: usize) -> f64 {
    let mut b = [0u8; 8];
    for (k, byte) in b.iter_mut().enumerate() {
        *byte = input.get(8 * i + k).copied().unwrap_or(0);
    }
    f64::from_le_bytes(b)
}

fuzz_target!(|input: &[u8]| {
    let flags = input.first().copied().unwrap_or(0);
    let body = input.get(1..).unwrap_or(&[]);
    let params = ScalingParams {
        axis: if flags & 1 != 0 {
            Axis::Prismatic
        } else {
            Axis::Revolute
        },
        resolution: f64_at(body, 0),
        gear_ratio: f64_at(body, 1),
        velocity_resolution: f64_at(body, 2),
        inverted: flags & 2 != 0,
        offset: f64_at(body, 3),
        rated_torque: f64_at(body, 4),
        torque_limit: f64_at(body, 5),
        velocity_limit: f64_at(body, 6),
    };
    let Ok(s) = JointScaling::new(params) else {
        return;
    };
    for i in 7..10 {
        let x = f64_at(body, i);
        let bits = x.to_bits();
        let n = bits as i32;
        assert!(s.position(n).is_finite());
        assert!(s.velocity(n).is_finite());
        assert!(s.torque(n as i16).is_finite());
        let results = [
            s.increments(x).map(|_| ()),
            s.velocity_units(x).map(|_| ()),
            s.per_mille(x).map(|_| ()),
            s.torque_command(x).map(|_| ()),
            s.velocity_command(x).map(|_| ()),
        ];
        for r in results {
            assert_eq!(r.is_err(), !x.is_finite());
            if let Err(e) = r {
                assert_eq!(e, UnitsError::NonFinite);
            }
        }
    }
});
