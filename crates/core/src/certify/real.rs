//! [`Iv`] as a number of the IK chain ([`Real`], `kinematics/real.rs`): the
//! chain of `kinematics::chain` evaluated in interval arithmetic encloses
//! the float chain over a box. Each method is `Iv`'s own (outward rounded);
//! `hypot` is √(x² + y²) and `unit_part` the clamp of a sine to [−1, 1].

use super::interval::Iv;
use crate::kinematics::Real;

impl Real for Iv {
    #[inline]
    fn cst(x: f64) -> Iv {
        Iv::point(x)
    }

    #[inline]
    fn add(&self, o: &Iv) -> Iv {
        Iv::add(self, o)
    }

    #[inline]
    fn sub(&self, o: &Iv) -> Iv {
        Iv::sub(self, o)
    }

    #[inline]
    fn mul(&self, o: &Iv) -> Iv {
        Iv::mul(self, o)
    }

    #[inline]
    fn div(&self, o: &Iv) -> Iv {
        Iv::div(self, o)
    }

    #[inline]
    fn neg(&self) -> Iv {
        Iv::neg(self)
    }

    #[inline]
    fn scale(&self, k: f64) -> Iv {
        Iv::scale(self, k)
    }

    #[inline]
    fn sqr(&self) -> Iv {
        Iv::sqr(self)
    }

    #[inline]
    fn sqrt(&self) -> Option<Iv> {
        Iv::sqrt(self)
    }

    #[inline]
    fn hypot(&self, y: &Iv) -> Iv {
        Iv::sqr(self)
            .add(&Iv::sqr(y))
            .sqrt()
            .expect("a sum of squares has a root")
    }

    #[inline]
    fn atan2(&self, x: &Iv) -> Iv {
        Iv::atan2(self, x)
    }

    #[inline]
    fn unit_part(&self) -> Option<Iv> {
        if self.lo > 1.0 || self.hi < -1.0 {
            None
        } else {
            Some(self.clamp_unit())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The delegation reaches `Iv`'s own methods (no recursion, the same
    /// results), and the two methods of its own enclose.
    #[test]
    fn the_trait_is_ivs_arithmetic() {
        let (a, b) = (Iv::new(-0.3, 0.7), Iv::new(1.5, 2.0));
        assert_eq!(Real::add(&a, &b), Iv::add(&a, &b));
        assert_eq!(Real::sub(&a, &b), Iv::sub(&a, &b));
        assert_eq!(Real::mul(&a, &b), Iv::mul(&a, &b));
        assert_eq!(Real::div(&a, &b), Iv::div(&a, &b));
        assert_eq!(Real::neg(&a), Iv::neg(&a));
        assert_eq!(Real::scale(&a, 3.0), Iv::scale(&a, 3.0));
        assert_eq!(Real::sqr(&a), Iv::sqr(&a));
        assert_eq!(Real::sqrt(&b), Iv::sqrt(&b));
        assert_eq!(Real::atan2(&a, &b), Iv::atan2(&a, &b));
        assert_eq!(<Iv as Real>::cst(0.25), Iv::point(0.25));
        let h = a.hypot(&b);
        assert!(h.contains(0.7f64.hypot(2.0)) && h.contains(1.5) && h.lo <= 1.5);
        assert_eq!(Iv::new(1.2, 3.0).unit_part(), None);
        assert_eq!(Iv::new(-3.0, -1.1).unit_part(), None);
        assert_eq!(Iv::new(0.5, 3.0).unit_part(), Some(Iv::new(0.5, 1.0)));
    }
}
