//! Dynamics benchmarks on `MOBILE_IIWA14`, cycling over 256 fixed random states like
//! Pinocchio's anchor kit (q uniform in the position limits, v in ±velocity limit, a in ±3,
//! τ in ±0.25·effort limit). Bench ids `dynamics/<algorithm>` are stable.

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_core::algorithms::{
    ReferenceFrame, aba, aba_derivatives, compute_minverse, crba, forward_kinematics,
    frame_jacobian, frame_placement, generalized_gravity, nonlinear_effects, rnea,
    rnea_derivatives,
};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_sim::plant::SplitMix64;
use nalgebra::SVector;
use std::hint::black_box;

const NV: usize = 10;
const STATES: usize = 256;

struct State {
    q: SVector<f64, NV>,
    v: SVector<f64, NV>,
    a: SVector<f64, NV>,
    tau: SVector<f64, NV>,
}

/// Uniform in (lo, hi].
fn within(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.uniform()
}

fn states(model: &Model<NV>) -> Vec<State> {
    let mut rng = SplitMix64::new(1);
    (0..STATES)
        .map(|_| {
            let j = &model.joints;
            State {
                q: SVector::from_fn(|i, _| within(&mut rng, j[i].limits.lower, j[i].limits.upper)),
                v: SVector::from_fn(|i, _| {
                    within(&mut rng, -j[i].limits.velocity, j[i].limits.velocity)
                }),
                a: SVector::from_fn(|_, _| within(&mut rng, -3.0, 3.0)),
                tau: SVector::from_fn(|i, _| {
                    0.25 * within(&mut rng, -j[i].limits.effort, j[i].limits.effort)
                }),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = &MOBILE_IIWA14;
    let ee = model.frame_index("ee").expect("ee frame");
    let xs = states(model);
    let mut data = Box::new(Data::<NV>::new());
    let mut group = c.benchmark_group("dynamics");
    macro_rules! cycle {
        ($name:literal, |$s:ident, $d:ident| $body:expr) => {{
            let mut k = 0;
            group.bench_function($name, |b| {
                b.iter(|| {
                    let $s = &xs[k % STATES];
                    k += 1;
                    let $d = &mut *data;
                    black_box($body);
                })
            });
        }};
    }
    cycle!("fk_frame_placement", |s, d| {
        forward_kinematics(model, d, black_box(&s.q));
        frame_placement(model, d, ee).unwrap()
    });
    cycle!("frame_jacobian_lwa", |s, d| {
        *frame_jacobian(
            model,
            d,
            black_box(&s.q),
            ee,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap()
    });
    cycle!("rnea", |s, d| *rnea(model, d, black_box(&s.q), &s.v, &s.a));
    cycle!("nonlinear_effects", |s, d| {
        *nonlinear_effects(model, d, black_box(&s.q), &s.v)
    });
    cycle!("generalized_gravity", |s, d| {
        *generalized_gravity(model, d, black_box(&s.q))
    });
    cycle!("crba", |s, d| crba(model, d, black_box(&s.q))[(0, 0)]);
    cycle!("aba", |s, d| *aba(model, d, black_box(&s.q), &s.v, &s.tau));
    cycle!("minv", |s, d| compute_minverse(model, d, black_box(&s.q))
        .unwrap()[(0, 0)]);
    cycle!("rnea_derivatives", |s, d| {
        rnea_derivatives(model, d, black_box(&s.q), &s.v, &s.a);
        d.dtau_dq[(0, 0)]
    });
    cycle!("aba_derivatives", |s, d| {
        aba_derivatives(model, d, black_box(&s.q), &s.v, &s.tau).unwrap();
        d.ddq_dq[(0, 0)]
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
