use std::f64::consts::PI;
use urkin_kinematics::RobotModel;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn probe_c3() {
    for name in ["ur10e", "ur5", "ur5-paper", "ur3"] {
        let model = RobotModel::preset(name).unwrap();
        let dh = model.dh();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 500;
        let (mut over_true, mut over_q1, mut over_q5, mut over_all) = (0, 0, 0, 0);
        let mut max_dq1: f64 = 0.0; let mut max_dq234: f64 = 0.0;
        for _ in 0..n {
            let mut q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-PI..PI));
            q[2] = PI - 1e-8;
            let t = model.flange_target(&model.forward(&q).unwrap()).unwrap();
            let r = &t.rotation; let p = &t.position;
            // urkin's q1 (eq 14)
            let a = p.y - dh.d6 * r[(1, 2)];
            let b = p.x - dh.d6 * r[(0, 2)];
            let disc = b * b + a * a - dh.d4 * dh.d4;
            let root = disc.max(0.0).sqrt();
            let base = b.atan2(-a);
            let half = root.atan2(dh.d4);
            let q1s = [half + base, -half + base];
            let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
            let q1 = *q1s.iter().min_by(|x, y| wrap(**x - q[0]).abs().total_cmp(&wrap(**y - q[0]).abs())).unwrap();
            max_dq1 = max_dq1.max(wrap(q1 - q[0]).abs());
            let c3_with = |q1: f64, s5: f64, q234: f64| {
                let (s1, c1) = q1.sin_cos();
                let (s234, c234) = q234.sin_cos();
                let kc = c1 * p.x + s1 * p.y - s234 * dh.d5 + c234 * s5 * dh.d6;
                let ks = p.z - dh.d1 + c234 * dh.d5 + s234 * s5 * dh.d6;
                (ks * ks + kc * kc - dh.a2 * dh.a2 - dh.a3 * dh.a3) / (2.0 * dh.a2 * dh.a3)
            };
            let q234_true = q[1] + q[2] + q[3];
            let s5_true = q[4].sin();
            // urkin's q5 and q234
            let (s1, c1) = q1.sin_cos();
            let d = c1 * r[(1, 1)] - s1 * r[(0, 1)];
            let e = s1 * r[(0, 0)] - c1 * r[(1, 0)];
            let s5_abs = e.hypot(d);
            let c5 = s1 * r[(0, 2)] - c1 * r[(1, 2)];
            let sigma = q[4].sin().signum();
            let q6 = (sigma * d).atan2(sigma * e);
            let (s6, c6) = q6.sin_cos();
            let f = c5 * c6;
            let q234 = if f * f + s6 * s6 >= 0.5 {
                let c = c1 * r[(0, 0)] + s1 * r[(1, 0)];
                let r31 = r[(2, 0)];
                (r31 * f - s6 * c).atan2(f * c + s6 * r31)
            } else {
                let approach = c1 * r[(0, 2)] + s1 * r[(1, 2)];
                (-sigma * r[(2, 2)]).atan2(-sigma * approach)
            };
            max_dq234 = max_dq234.max(wrap(q234 - q234_true).abs());
            let over = |c: f64| usize::from(c * c > 1.0);
            over_true += over(c3_with(q[0], s5_true, q234_true));
            over_q1 += over(c3_with(q1, s5_true, q234_true));
            over_q5 += over(c3_with(q1, sigma * s5_abs, q234_true));
            over_all += over(c3_with(q1, sigma * s5_abs, q234));
        }
        eprintln!("{name}: c3 beyond -1 with true angles {over_true}, urkin q1 {over_q1}, +urkin s5 {over_q5}, +urkin q234 {over_all} (of {n}); max |dq1| {max_dq1:.1e} |dq234| {max_dq234:.1e}; disc-related: d4 {}", dh.d4);
    }
}
