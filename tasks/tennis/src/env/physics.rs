//! One physics sub-step of a Tennis game: joints, ball flight, wall and bat contacts.
//!
//! Only the bat (the last link) collides with the ball; the other links and the base let it
//! through, as in the paper's task where the last segment alone serves as a bat.

use super::TennisConfig;

/// The ball and what of the arm the contacts need, of one game.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ball {
    pub p: [f64; 2],
    pub v: [f64; 2],
    /// The ball's centre in the bat's frame (along the bat from the last joint, across along its
    /// left normal) at the end of the previous sub-step: the start of the swept contact test
    /// that stops a fast bat from passing through the ball.
    pub local: [f64; 2],
}

/// What happened in one sub-step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Events {
    /// Height of a wall impact.
    pub wall: Option<f64>,
    pub bat: bool,
    /// A bat contact that left the ball moving towards the wall.
    pub bat_towards_wall: bool,
    /// The bat contact's geometry, when `bat`.
    pub strike: Option<BatStrike>,
}

/// One bat contact: what any bat must present to send the ball off as this one did. The
/// impulse is along `normal` alone (no friction), so the ball leaves with the same velocity from
/// every bat whose surface touches it at `point` with that outward normal, the touching point
/// moving along the normal at `normal_speed`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BatStrike {
    /// The touching point of the bat (its last link's segment), world frame.
    pub point: [f64; 2],
    /// Unit normal from that point to the ball's centre.
    pub normal: [f64; 2],
    /// Distance of `point` from the last joint along the bat, in [0, bat length].
    pub along: f64,
    /// On the bat's face (`normal` across the bat); false at a round end.
    pub on_face: bool,
    /// The touching point's velocity along `normal`, m/s.
    pub normal_speed: f64,
    /// The ball's centre at the contact (`point + radius * normal`).
    pub centre: [f64; 2],
    /// The ball's velocity just before and just after the contact, m/s.
    pub ball_in: [f64; 2],
    pub ball_out: [f64; 2],
    /// When in its control step the contact happened (s from the step's start): the end of
    /// the sub-step whose joints it saw. Set by the caller, which knows the sub-step.
    pub time: f64,
}

/// The bat's pose and motion: last joint `a`, its velocity `va`, unit direction, angular speed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bat {
    pub a: [f64; 2],
    pub va: [f64; 2],
    pub dir: [f64; 2],
    pub omega: f64,
    pub len: f64,
}

/// Forward kinematics and rigid-body velocity of the last link, without allocating: each joint's
/// velocity is the previous one's plus omega_abs x (link vector).
#[inline]
pub(crate) fn bat(links: &[f64], q: &[f64], qd: &[f64]) -> Bat {
    let n = links.len();
    let (mut p, mut v) = ([0.0f64; 2], [0.0f64; 2]);
    let (mut theta, mut omega) = (0.0f64, 0.0f64);
    for k in 0..n - 1 {
        theta += q[k];
        omega += qd[k];
        let (s, c) = theta.sin_cos();
        let d = [links[k] * c, links[k] * s];
        p = [p[0] + d[0], p[1] + d[1]];
        v = [v[0] - omega * d[1], v[1] + omega * d[0]];
    }
    theta += q[n - 1];
    omega += qd[n - 1];
    let (s, c) = theta.sin_cos();
    Bat { a: p, va: v, dir: [c, s], omega, len: links[n - 1] }
}

/// The bat tip after joints `q` move at `qd` for `t` seconds (the joints' motion is exact: constant
/// speeds over the step).
pub(crate) fn tip(links: &[f64], q: &[f64], qd: &[f64], t: f64) -> [f64; 2] {
    let (mut p, mut theta) = ([0.0f64; 2], 0.0f64);
    for ((l, qi), di) in links.iter().zip(q).zip(qd) {
        theta += qi + t * di;
        p = [p[0] + l * theta.cos(), p[1] + l * theta.sin()];
    }
    p
}

/// `p` in the bat's frame: (along the bat from the last joint, across along its left normal).
#[inline]
pub(crate) fn local_of(bat: &Bat, p: [f64; 2]) -> [f64; 2] {
    let d = [p[0] - bat.a[0], p[1] - bat.a[1]];
    [d[0] * bat.dir[0] + d[1] * bat.dir[1], -d[0] * bat.dir[1] + d[1] * bat.dir[0]]
}

/// Where, in the bat's frame, the ball's centre moving straight from `p0` to `p1` first comes
/// within `r` of the segment [0, len] x {0} (a capsule test), if it does.
///
/// Both the ball and the bat move during a sub-step; taking the ball's path in the bat's frame
/// as straight is exact for a translating bat and close for one turning by a few degrees.
fn first_contact(p0: [f64; 2], p1: [f64; 2], len: f64, r: f64) -> Option<[f64; 2]> {
    let at = |s: f64| [p0[0] + s * (p1[0] - p0[0]), p0[1] + s * (p1[1] - p0[1])];
    let dist2 = |p: [f64; 2]| {
        let du = p[0] - p[0].clamp(0.0, len);
        du * du + p[1] * p[1]
    };
    let mut best: Option<f64> = None;
    let sigma = if p0[1] >= 0.0 { 1.0 } else { -1.0 };
    if dist2(p0) >= r * r {
        // The blade's faces: |w| comes down to r during the sub-step. The crossing must lie on
        // the ball's path (w0 >= r, so the fraction s is in (0, 1]) and on the bat: a ball that
        // starts beside an end with |w| < r can only reach the bat through that round end, and an
        // extrapolated face crossing would pull it back onto the face from beyond the end.
        let (w0, w1) = (sigma * p0[1], sigma * p1[1]);
        if w0 >= r && w1 < r {
            let s = (w0 - r) / (w0 - w1);
            let u = at(s)[0];
            if (0.0..=len).contains(&u) {
                best = Some(s);
            }
        }
        // The round ends: |p(s) - e| = r, the first root in [0, 1].
        let d = [p1[0] - p0[0], p1[1] - p0[1]];
        let a = d[0] * d[0] + d[1] * d[1];
        for e in [0.0, len] {
            let m = [p0[0] - e, p0[1]];
            let b = m[0] * d[0] + m[1] * d[1];
            let c = m[0] * m[0] + m[1] * m[1] - r * r;
            let disc = b * b - a * c;
            if a > 0.0 && disc >= 0.0 {
                let s = (-b - disc.sqrt()) / a;
                if (0.0..=1.0).contains(&s) && best.is_none_or(|t| s < t) {
                    best = Some(s);
                }
            }
        }
        best.map(at)
    } else {
        // Already touching (a ball resting on the bat, or pushed out to exactly r last time):
        // keep it on the side it was on, even if the bat has since swept past its centre.
        let c = [p1[0], sigma * p1[1].abs()];
        let swept = sigma * p1[1] < 0.0 && (0.0..=len).contains(&p1[0]);
        (swept || dist2(c) < r * r).then_some(c)
    }
}

/// Advances one game by `h`: joints at speed `qd`, then the ball, then the wall, then the bat.
#[inline]
pub(crate) fn substep(cfg: &TennisConfig, links: &[f64], q: &mut [f64], qd: &[f64], ball: &mut Ball, h: f64) -> Events {
    let mut ev = Events::default();
    for (qi, &di) in q.iter_mut().zip(qd) {
        *qi += h * di;
    }
    // Exact for constant gravity (velocity Verlet), so free flight has no integration error;
    // plain semi-implicit Euler would be off by g h t / 2 (1 cm after 0.5 s at h = 4 ms).
    let g = cfg.gravity;
    ball.p[0] += h * ball.v[0];
    ball.p[1] += h * ball.v[1] - 0.5 * g * h * h;
    ball.v[1] -= g * h;

    let r = cfg.ball_radius;
    if ball.p[0] + r > cfg.wall_x && ball.v[0] > 0.0 {
        ball.v[0] *= -cfg.wall_restitution;
        ball.p[0] = cfg.wall_x - r;
        ev.wall = Some(ball.p[1]);
    }

    let bat = bat(links, q, qd);
    let p1 = local_of(&bat, ball.p);
    let contact = first_contact(ball.local, p1, bat.len, r).map(|c| {
        // Contact point on the bat now and the unit normal from it to the ball's centre.
        let uc = c[0].clamp(0.0, bat.len);
        let (du, w) = (c[0] - uc, c[1]);
        let dist = (du * du + w * w).sqrt();
        let (nu, nw) = if dist > 0.0 { (du / dist, w / dist) } else { (0.0, 1.0) };
        let n = [nu * bat.dir[0] - nw * bat.dir[1], nu * bat.dir[1] + nw * bat.dir[0]];
        ([bat.a[0] + uc * bat.dir[0], bat.a[1] + uc * bat.dir[1]], n, uc, du == 0.0)
    });
    if let Some((pt, n, along, on_face)) = contact {
        let rel = [pt[0] - bat.a[0], pt[1] - bat.a[1]];
        let vp = [bat.va[0] - bat.omega * rel[1], bat.va[1] + bat.omega * rel[0]];
        let vn = (ball.v[0] - vp[0]) * n[0] + (ball.v[1] - vp[1]) * n[1];
        if vn < 0.0 {
            let ball_in = ball.v;
            let k = (1.0 + cfg.bat_restitution) * vn;
            ball.v = [ball.v[0] - k * n[0], ball.v[1] - k * n[1]];
            ev.bat = true;
            ev.bat_towards_wall = ball.v[0] > 0.0;
            let normal_speed = vp[0] * n[0] + vp[1] * n[1];
            let centre = [pt[0] + r * n[0], pt[1] + r * n[1]];
            ev.strike = Some(BatStrike {
                point: pt,
                normal: n,
                along,
                on_face,
                normal_speed,
                centre,
                ball_in,
                ball_out: ball.v,
                time: 0.0,
            });
        }
        ball.p = [pt[0] + r * n[0], pt[1] + r * n[1]];
    }
    ball.local = local_of(&bat, ball.p);
    ev
}

#[cfg(test)]
mod tests {
    use super::first_contact;

    const LEN: f64 = 0.25;
    const R: f64 = 0.05;

    /// A ball beside the bat's far end, within a radius of the blade's line but outside the
    /// capsule, moving away along the bat and slightly down: it never touches the bat. Before the
    /// range check, the face crossing extrapolated to s = -20 along its path landed on the blade
    /// and counted as a hit (the contact flaw found in 600 evaluation games).
    #[test]
    fn a_ball_beside_the_end_moving_away_does_not_touch() {
        let p0 = [LEN + 0.045, 0.03];
        let p1 = [LEN + 0.05, 0.029];
        assert!((p0[0] - LEN).hypot(p0[1]) > R, "the start must be outside the capsule");
        assert_eq!(first_contact(p0, p1, LEN, R), None);
    }

    /// The same start moving towards the bat's end touches the round end, not the face.
    #[test]
    fn a_ball_beside_the_end_moving_in_touches_the_round_end() {
        let p0 = [LEN + 0.045, 0.03];
        let p1 = [LEN + 0.01, 0.02];
        let c = first_contact(p0, p1, LEN, R).expect("the path enters the end cap");
        assert!(c[0] > LEN, "contact on the end cap, beyond the blade: {c:?}");
        assert!(((c[0] - LEN).hypot(c[1]) - R).abs() < 1e-9, "on the cap's circle: {c:?}");
    }

    /// A ball falling onto the middle of the blade hits the face at |w| = r.
    #[test]
    fn a_ball_falling_onto_the_blade_hits_the_face() {
        let c = first_contact([0.1, 0.08], [0.1, 0.0], LEN, R).expect("face hit");
        assert!((c[0] - 0.1).abs() < 1e-12 && (c[1] - R).abs() < 1e-12, "{c:?}");
        assert_eq!(first_contact([0.1, 0.08], [0.1, 0.06], LEN, R), None);
    }
}
