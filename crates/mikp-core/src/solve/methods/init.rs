//! Start points. Algorithm 2: the posture of the library (or `q0`) with the smallest RMS
//! residual. Algorithm 8: per joint, the search for an interval over which the joint's
//! least-squares correction changes sign (the ends move inwards by 1/128 of the range, at most
//! 64 times), the start value being the sign change by linear interpolation. Algorithm 10:
//! per joint, range refinement: the residual as a function of that joint alone (others
//! fixed) is sampled over the joint's range and the range narrowed around its minimum.
//!
//! Algorithm 10 here is changed (method `interval_init`), because the seed's reading, one
//! range per equation intersected over the equations, leaves an empty range as soon as two
//! equations want the joint in different places (which one joint of many usually cannot
//! avoid), and then stops: the summed residual has a minimum wherever the equations do.
//! [`extremum_ranges`] is Algorithm 10 as in the seed (method `interval_init_seed`).

use super::super::descent::{Ctx, clamp};
use super::super::linalg::pinv_solve;
use super::super::workspace::Workspace;

/// The cost at `q` (no Jacobian).
fn cost(ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace) -> f64 {
    ctx.problem.evaluate(q, ws, true, false);
    ws.candidate.cost
}

/// The joint's range for searches: the problem's bounds (the model's limits, narrowed by a
/// tracker's frame or by chain selection), or [-pi, pi] where a bound is infinite.
fn range(ctx: &Ctx<'_, '_>, i: usize) -> (f64, f64) {
    let (lower, upper) = (ctx.problem.lower()[i], ctx.problem.upper()[i]);
    let lo = if lower.is_finite() { lower } else { -std::f64::consts::PI };
    let hi = if upper.is_finite() { upper } else { std::f64::consts::PI };
    (lo, hi)
}

/// Algorithm 2: `q0` or the library posture with the smallest residual (`q0` on ties). The
/// library is the model's named postures plus the options' ones.
pub(crate) fn posture_library(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let model = ctx.problem.model;
    let mut best = (cost(ctx, q0, ws), q0.to_vec());
    for (_, posture) in model.postures().iter().chain(&ctx.opts.postures) {
        if posture.len() != model.dof() {
            continue;
        }
        let mut p = posture.clone();
        clamp(ctx.problem, &mut p);
        let c = cost(ctx, &p, ws);
        if c < best.0 {
            best = (c, p);
        }
    }
    best.1
}

/// Joint `i`'s component of the least-squares correction at `q`.
fn correction(ctx: &Ctx<'_, '_>, q: &[f64], i: usize, ws: &mut Workspace, dq: &mut [f64]) -> f64 {
    ctx.problem.evaluate(q, ws, false, true);
    pinv_solve(ws.current.jacobian.as_ref(), &ws.current.e, 0.0, dq);
    dq[i]
}

/// Algorithm 8 for every joint in turn (Gauss-Seidel: later joints see the earlier choices).
pub(crate) fn interval_search(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let mut q = q0.to_vec();
    let mut dq = vec![0.0; q.len()];
    for i in 0..q.len() {
        if ctx.cancel.check().is_some() {
            break;
        }
        let (lo, hi) = range(ctx, i);
        let step = (hi - lo) / 128.0;
        let (mut a, mut b) = (lo, hi);
        let mut probe = q.clone();
        for _ in 0..64 {
            if a >= b {
                break;
            }
            probe[i] = a;
            let va = correction(ctx, &probe, i, ws, &mut dq);
            probe[i] = b;
            let vb = correction(ctx, &probe, i, ws, &mut dq);
            if va * vb < 0.0 {
                q[i] = a + (b - a) * va / (va - vb);
                break;
            }
            a += step;
            b -= step;
        }
    }
    q
}

/// Algorithm 10 for every joint in turn: 33 samples over the range, then 17 around the best.
pub(crate) fn range_refinement(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let mut q = q0.to_vec();
    for i in 0..q.len() {
        if ctx.cancel.check().is_some() {
            break;
        }
        let (mut lo, mut hi) = range(ctx, i);
        let mut best = (cost(ctx, &q, ws), q[i]);
        for samples in [33usize, 17] {
            let h = (hi - lo) / (samples - 1) as f64;
            let mut probe = q.clone();
            for s in 0..samples {
                probe[i] = lo + h * s as f64;
                let c = cost(ctx, &probe, ws);
                if c < best.0 {
                    best = (c, probe[i]);
                }
            }
            let (l0, h0) = range(ctx, i);
            lo = (best.1 - h).max(l0);
            hi = (best.1 + h).min(h0);
        }
        q[i] = best.1;
    }
    q
}

/// Samples of a joint's range in [`extremum_ranges`]: 1/128 of the range apart, Algorithm 8's step.
const EXTREMUM_SAMPLES: usize = 129;

/// The samples where one equation's row `f` (sampled over a joint's range) can be met: the
/// pieces between its extremum points (where `f` is monotone) over which it changes sign, or,
/// when it never does, the pieces meeting at its value nearest zero.
fn meetable(f: &[f64]) -> Vec<bool> {
    let n = f.len();
    let mut breaks = vec![0];
    breaks.extend((1..n - 1).filter(|&s| (f[s] - f[s - 1]) * (f[s + 1] - f[s]) < 0.0));
    breaks.push(n - 1);
    let mut mask = vec![false; n];
    let mut any = false;
    for w in breaks.windows(2) {
        let (a, b) = (f[w[0]], f[w[1]]);
        if a.min(b) <= 0.0 && a.max(b) >= 0.0 {
            mask[w[0]..=w[1]].iter_mut().for_each(|m| *m = true);
            any = true;
        }
    }
    if !any {
        let near = (0..n).min_by(|&a, &b| f[a].abs().total_cmp(&f[b].abs())).unwrap_or(0);
        for w in breaks.windows(2).filter(|w| w[0] <= near && near <= w[1]) {
            mask[w[0]..=w[1]].iter_mut().for_each(|m| *m = true);
        }
    }
    mask
}

/// Algorithm 10 as in the seed: for each joint (column of `E`) in turn, the others at their
/// current values, each equation's row is analysed as a function of that joint alone (its
/// extremum points over the joint's range, sampled every 1/128 of it) and the joint's range
/// narrowed to where the row can be met ([`meetable`]); rows the joint does not move leave the
/// range as it is. The joint then takes the value of least residual in its range. "If the
/// ranges of theta_j are empty then terminate": the search stops at the first joint whose
/// range is empty, leaving it and the later joints as they were.
pub(crate) fn extremum_ranges(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let mut q = q0.to_vec();
    let mut values: Vec<f64> = Vec::new();
    let mut costs = [0.0; EXTREMUM_SAMPLES];
    for i in 0..q.len() {
        if ctx.cancel.check().is_some() {
            break;
        }
        let (lo, hi) = range(ctx, i);
        let h = (hi - lo) / (EXTREMUM_SAMPLES - 1) as f64;
        let mut probe = q.clone();
        values.clear();
        for (s, cost) in costs.iter_mut().enumerate() {
            probe[i] = lo + h * s as f64;
            ctx.problem.evaluate(&probe, ws, true, false);
            values.extend_from_slice(&ws.candidate.e);
            *cost = ws.candidate.cost;
        }
        let rows = values.len() / EXTREMUM_SAMPLES;
        let mut allowed = [true; EXTREMUM_SAMPLES];
        let mut f = vec![0.0; EXTREMUM_SAMPLES];
        for r in 0..rows {
            f.iter_mut().enumerate().for_each(|(s, v)| *v = values[s * rows + r]);
            let (fmin, fmax) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            if fmax - fmin <= 1e-12 * (1.0 + fmax.abs().max(fmin.abs())) {
                continue;
            }
            for (a, m) in allowed.iter_mut().zip(meetable(&f)) {
                *a &= m;
            }
        }
        let best = (0..EXTREMUM_SAMPLES).filter(|&s| allowed[s]).min_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        match best {
            Some(s) => q[i] = lo + h * s as f64,
            None => break,
        }
    }
    q
}

/// Algorithm 8 then Algorithm 10 as in the seed, each start taken as it comes.
pub(crate) fn interval_then_extremum_ranges(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let searched = interval_search(ctx, q0, ws);
    extremum_ranges(ctx, &searched, ws)
}

/// Algorithms 8 then 10, each kept only where it lowers the residual.
pub(crate) fn interval_then_refine(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let mut best = (cost(ctx, q0, ws), q0.to_vec());
    for search in [interval_search as fn(&Ctx<'_, '_>, &[f64], &mut Workspace) -> Vec<f64>, range_refinement] {
        let q = search(ctx, &best.1, ws);
        let c = cost(ctx, &q, ws);
        if c < best.0 {
            best = (c, q);
        }
    }
    best.1
}
