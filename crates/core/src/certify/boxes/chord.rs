//! A cheap necessary condition of the certain-inside test
//! ([`IvBox::certainly_holds`]): the distance a family's turn and origin
//! spread move a point's local coordinates, in floats, so that most
//! candidate points of a failing common-point search are rejected without
//! interval arithmetic.

use nalgebra::{Matrix3, Vector3};

use super::IvBox;

/// A necessary condition of [`IvBox::certainly_holds`] in floats, from the
/// family's turn and the spread of its origin. At the middle origin o and
/// turns θ over [θ0, θ1]
/// (width Δ), x's coordinates v(θ) = Rz(θ)ᵀ·frameᵀ·(x − o) move by
/// v0(θ1) − v0(θ0) = 2·sin(Δ/2)·v1(θ̄) and v1(θ1) − v1(θ0) =
/// −2·sin(Δ/2)·v0(θ̄) (θ̄ the middle turn). Every enclosure of the local
/// coordinates is at least that wide, and lying inside by the margin
/// leaves it at most `room` wide: a point where 2·sin(Δ/2)·|v1(θ̄)|
/// exceeds the room along x (or |v0(θ̄)| the room along y) never holds,
/// and is rejected without the interval arithmetic. Likewise at the middle
/// turn, v_k spans Σᵢ |axesᵢₖ|·w(oᵢ) over the enclosed origins: wider than
/// the room, no point holds (`never`). The tilt of the hip mixes local x
/// and z, so for it only local y is bounded. Both bounds hold for the
/// enclosures `certainly_holds` computes from the same intervals, so its
/// answers are unchanged.
pub(super) struct TurnChord {
    origin: Vector3<f64>,
    /// frame · Rz(θ̄).
    axes: Matrix3<f64>,
    /// 2·|sin(Δ/2)|, less a relative 10⁻⁹ for the rounding.
    k: f64,
    /// Room along local x (∞ for a tilted box) and y, plus 10⁻⁹ cm.
    room: [f64; 2],
    /// No point holds: at the middle turn, the origin's spread alone
    /// makes a local coordinate wider than its room.
    never: bool,
}

impl TurnChord {
    /// The bounds of family `b`, for points `margin` inside its faces.
    pub(super) fn of(b: &IvBox, margin: f64) -> TurnChord {
        let room = |k: usize| b.hi[k].lo - b.lo[k].hi - 2.0 * margin + 1e-9;
        let axes = b.frame * Matrix3::new_rotation(b.turn.mid());
        let spread = |k: usize| {
            (0..3)
                .map(|i| axes[(i, k)].abs() * b.origin[i].width())
                .sum::<f64>()
                * (1.0 - 1e-9)
        };
        let checked: &[usize] = if b.tilt.is_some() { &[1] } else { &[0, 1, 2] };
        TurnChord {
            origin: Vector3::new(b.origin[0].mid(), b.origin[1].mid(), b.origin[2].mid()),
            axes,
            k: 2.0 * (0.5 * b.turn.width()).sin().abs() * (1.0 - 1e-9),
            room: [
                if b.tilt.is_some() {
                    f64::INFINITY
                } else {
                    room(0)
                },
                room(1),
            ],
            never: checked.iter().any(|&k| spread(k) > room(k)),
        }
    }

    /// The bounds of families `a` and `b`, `None` when either holds no
    /// point.
    pub(super) fn both(a: &IvBox, b: &IvBox, margin: f64) -> Option<[TurnChord; 2]> {
        let chords = [TurnChord::of(a, margin), TurnChord::of(b, margin)];
        (!chords.iter().any(|c| c.never)).then_some(chords)
    }

    /// False only where [`IvBox::certainly_holds`] is false too.
    #[inline]
    pub(super) fn may_hold(&self, x: &Vector3<f64>) -> bool {
        if self.k == 0.0 {
            return true;
        }
        let d = x - self.origin;
        let (v0, v1) = (self.axes.column(0).dot(&d), self.axes.column(1).dot(&d));
        self.k * v1.abs() <= self.room[0] && self.k * v0.abs() <= self.room[1]
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    use super::TurnChord;
    use crate::certify::boxes::{CERTAIN_MARGIN, IvBox};
    use crate::certify::interval::Iv;

    /// An interval of width up to `spread` about `centre`.
    fn around(rng: &mut SmallRng, centre: f64, spread: f64) -> Iv {
        let w = rng.random::<f64>() * spread;
        let lo = centre - rng.random::<f64>() * w;
        Iv::new(lo, lo + w)
    }

    /// Families of body and hip boxes (turns up to 0.02, 0.2 or 1 rad wide,
    /// origins spread up to 0.08, 0.8 or 4 cm), each tested at points of its middle box: a
    /// point [`TurnChord`] rejects never lies certainly inside, and the
    /// test both rejects and lets through points that hold.
    #[test]
    fn rejects_only_points_that_do_not_hold() {
        let mut rng = SmallRng::seed_from_u64(7);
        let (mut rejected, mut held) = (0, 0);
        for family in 0..400 {
            // Narrow families (most points hold) to wide ones (none do).
            let scale = [0.02, 0.2, 1.0][family % 3];
            let centre = rng.random_range(-3.0..3.0);
            let turn = around(&mut rng, centre, scale);
            let origin = [0, 1, 2].map(|_| {
                let centre = rng.random_range(-5.0..5.0);
                around(&mut rng, centre, 4.0 * scale)
            });
            let b = if family % 4 < 2 {
                let frame: Matrix3<f64> = Rotation3::from_euler_angles(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                )
                .into_inner();
                let psi = around(&mut rng, 20.0, 2.0);
                IvBox::body([2.5, 1.5], &origin, &frame, &turn, &psi)
            } else {
                let centre = rng.random_range(-1.0..1.0);
                let tilt = around(&mut rng, centre, 0.2);
                IvBox::hip([6.0, 2.0, 2.0], &origin, &turn, (tilt.sin(), tilt.cos()))
            };
            let chord = TurnChord::of(&b, CERTAIN_MARGIN);
            let Some(m) = b.middle() else { continue };
            for _ in 0..50 {
                let local =
                    Vector3::from_fn(|k, _| rng.random_range(-1.0..1.0) * m.half_extents[k]);
                let x = m.centre + m.axes * local;
                let holds = b.certainly_holds(&x, CERTAIN_MARGIN);
                let may = !chord.never && chord.may_hold(&x);
                assert!(
                    may || !holds,
                    "family {family}: rejected a point that holds"
                );
                rejected += usize::from(!may);
                held += usize::from(holds);
            }
        }
        assert!(rejected > 1000, "only {rejected} points rejected");
        assert!(held > 100, "only {held} points hold");
    }

    /// A body box turning by 0.1 rad about a fixed origin, at points on
    /// its axis: the interval test holds out to about room / (2·sin 0.05)
    /// and the chord test rejects from just beyond, so the bound is tight
    /// (a factor off in it fails here).
    #[test]
    fn the_bound_is_tight_along_a_body_axis() {
        let origin = [Iv::point(1.0), Iv::point(-2.0), Iv::point(0.5)];
        let turn = Iv::new(0.3, 0.4);
        let b = IvBox::body(
            [2.5, 1.5],
            &origin,
            &Matrix3::identity(),
            &turn,
            &Iv::point(200.0),
        );
        let chord = TurnChord::of(&b, CERTAIN_MARGIN);
        assert!(!chord.never);
        let axis = Vector3::new(-(0.35f64).sin(), (0.35f64).cos(), 0.0);
        let at = |y: f64| Vector3::new(1.0, -2.0, 0.5) + axis * y;
        let (mut last_held, mut first_rejected) = (0.0, f64::INFINITY);
        for k in 1..2000 {
            let y = 0.05 * k as f64;
            let (holds, may) = (
                b.certainly_holds(&at(y), CERTAIN_MARGIN),
                chord.may_hold(&at(y)),
            );
            assert!(may || !holds, "rejected at {y} cm, where it holds");
            if holds {
                last_held = y;
            }
            if !may {
                first_rejected = first_rejected.min(y);
            }
        }
        let limit = (5.0 - 2.0 * CERTAIN_MARGIN) / (2.0 * (0.05f64).sin());
        assert!(
            last_held > 0.98 * limit,
            "held only to {last_held} of {limit} cm"
        );
        assert!(
            first_rejected < 1.02 * limit,
            "rejected only from {first_rejected} cm"
        );
    }
}
