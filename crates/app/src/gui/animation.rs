//! Keyframes of all models' transforms and their interpolation.
//!
//! The seed interpolated the 4×4 matrices entry by entry, which shears and shrinks a model
//! half way through a rotation. Here each matrix is split into scale, rotation and
//! translation; scale and translation are interpolated linearly and rotation by slerp.
//!
//! A keyframe keys each transform by the model's [`ModelId`], so keys follow their models
//! however the scene's list changes.

use std::collections::BTreeMap;

use glam::{Mat4, Quat, Vec3};

use super::model::ModelId;

/// The transforms of every model at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// The transform of each model there was when the keyframe was taken (or that inherited
    /// one, as the parts of a cut model do).
    pub transforms: BTreeMap<ModelId, Mat4>,
}

/// The transform between `a` (t = 0) and `b` (t = 1): translation and scale linear, rotation
/// by the shorter slerp. `t` is clamped to [0, 1]. Needs matrices without shear (products of
/// translation, rotation and scale, as the GUI builds them).
pub fn interpolate(a: Mat4, b: Mat4, t: f32) -> Mat4 {
    let t = t.clamp(0.0, 1.0);
    // Exact ends: a player resting on a keyframe shows exactly what was stored.
    if t == 0.0 {
        return a;
    }
    if t == 1.0 {
        return b;
    }
    let (sa, ra, ta) = a.to_scale_rotation_translation();
    let (sb, rb, tb) = b.to_scale_rotation_translation();
    Mat4::from_scale_rotation_translation(sa.lerp(sb, t), ra.slerp(rb, t), ta.lerp(tb, t))
}

/// The keyframes, and a clock that plays through them one second apart (divided by speed).
#[derive(Clone, Debug)]
pub struct Animation {
    /// Stored keyframes, in the order added.
    pub keyframes: Vec<Keyframe>,
    /// Whether the clock runs.
    pub playing: bool,
    /// Start again after the last keyframe instead of stopping there.
    pub looping: bool,
    /// Keyframe intervals per second.
    pub speed: f32,
    /// Position in keyframe intervals: 1.5 is half way from keyframe 1 to keyframe 2.
    pub time: f32,
}

impl Default for Animation {
    fn default() -> Self {
        Self {
            keyframes: Vec::new(),
            playing: false,
            looping: true,
            speed: 1.0,
            time: 0.0,
        }
    }
}

impl Animation {
    /// Whether there is anything to play (two keyframes at least, as in the seed).
    pub fn can_play(&self) -> bool {
        self.keyframes.len() >= 2
    }

    /// Length in keyframe intervals.
    pub fn duration(&self) -> f32 {
        self.keyframes.len().saturating_sub(1) as f32
    }

    /// Advances the clock by `dt` seconds; stops at the end unless looping.
    pub fn advance(&mut self, dt: f32) {
        if !self.playing || !self.can_play() {
            self.playing = false;
            return;
        }
        let end = self.duration();
        self.time += dt * self.speed;
        if self.time >= end {
            if self.looping {
                self.time %= end;
            } else {
                self.time = end;
                self.playing = false;
            }
        }
    }

    /// The transform of model `model` at the current time; `None` when a keyframe lacks
    /// that model (it was opened after the keyframes were taken).
    pub fn transform(&self, model: ModelId) -> Option<Mat4> {
        if self.keyframes.is_empty() {
            return None;
        }
        let last = self.keyframes.len() - 1;
        let time = self.time.clamp(0.0, last as f32);
        let i = (time.floor() as usize).min(last.saturating_sub(1));
        let a = self.keyframes[i].transforms.get(&model)?;
        let Some(next) = self.keyframes.get(i + 1) else {
            return Some(*a);
        };
        let b = next.transforms.get(&model)?;
        Some(interpolate(*a, *b, time - i as f32))
    }
}

/// A transform kept as its parts, so the GUI can edit each and compose without shear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trs {
    /// Translation, world units.
    pub translation: Vec3,
    /// Rotation.
    pub rotation: Quat,
    /// Scale per axis.
    pub scale: Vec3,
}

impl Default for Trs {
    fn default() -> Self {
        Self {
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
        }
    }
}

impl Trs {
    /// Translation · rotation · scale.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// The parts of a shear-free matrix.
    pub fn from_matrix(m: Mat4) -> Self {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        Self {
            translation,
            rotation,
            scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn close(a: Mat4, b: Mat4) -> bool {
        a.abs_diff_eq(b, 1e-5)
    }

    #[test]
    fn endpoints_are_exact() {
        let a = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_y(0.3),
            Vec3::new(4.0, 5.0, 6.0),
        );
        let b = Mat4::from_rotation_z(1.0) * Mat4::from_translation(Vec3::X);
        assert_eq!(interpolate(a, b, 0.0), a);
        assert_eq!(interpolate(a, b, 1.0), b);
        assert_eq!(interpolate(a, b, -1.0), a);
        assert_eq!(interpolate(a, b, 2.0), b);
    }

    #[test]
    fn midpoint_rotation_is_the_slerp() {
        // 0 to 90 degrees about z: half way is 45 degrees, which the entry-wise lerp of the
        // seed gets wrong (it yields a matrix scaled by cos 45° ≈ 0.707).
        let a = Mat4::IDENTITY;
        let b = Mat4::from_rotation_z(FRAC_PI_2);
        let mid = interpolate(a, b, 0.5);
        assert!(close(mid, Mat4::from_rotation_z(FRAC_PI_2 / 2.0)));
        let x = mid.transform_vector3(Vec3::X);
        assert!((x.length() - 1.0).abs() < 1e-5, "length kept: {x}");
        let h = std::f32::consts::FRAC_1_SQRT_2;
        assert!(x.abs_diff_eq(Vec3::new(h, h, 0.0), 1e-5));
    }

    #[test]
    fn translation_and_scale_are_linear() {
        let a = Mat4::from_scale_rotation_translation(Vec3::ONE, Quat::IDENTITY, Vec3::ZERO);
        let b = Mat4::from_scale_rotation_translation(
            Vec3::new(3.0, 1.0, 5.0),
            Quat::IDENTITY,
            Vec3::new(2.0, -4.0, 8.0),
        );
        let q = interpolate(a, b, 0.25);
        let (s, r, t) = q.to_scale_rotation_translation();
        assert!(s.abs_diff_eq(Vec3::new(1.5, 1.0, 2.0), 1e-5));
        assert!(t.abs_diff_eq(Vec3::new(0.5, -1.0, 2.0), 1e-5));
        assert!(r.abs_diff_eq(Quat::IDENTITY, 1e-6));
    }

    #[test]
    fn no_shear_under_rotation_and_nonuniform_scale() {
        let a = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 3.0, 1.0),
            Quat::IDENTITY,
            Vec3::ZERO,
        );
        let b = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 3.0, 1.0),
            Quat::from_rotation_z(2.0),
            Vec3::ZERO,
        );
        for i in 1..10 {
            let m = interpolate(a, b, i as f32 / 10.0);
            // Columns of R·S are orthogonal; a shear would tilt them towards each other.
            let (x, y, z) = (
                m.x_axis.truncate(),
                m.y_axis.truncate(),
                m.z_axis.truncate(),
            );
            assert!(x.dot(y).abs() < 1e-4 && y.dot(z).abs() < 1e-4 && x.dot(z).abs() < 1e-4);
            assert!((x.length() - 1.0).abs() < 1e-5 && (y.length() - 3.0).abs() < 1e-4);
        }
    }

    #[test]
    fn player_walks_keyframes_and_loops() {
        let mut ids = super::super::model::ModelIds::default();
        let (model, other) = (ids.issue(), ids.issue());
        let key = |x: f32| Keyframe {
            transforms: BTreeMap::from([(model, Mat4::from_translation(Vec3::new(x, 0.0, 0.0)))]),
        };
        let mut anim = Animation {
            keyframes: vec![key(0.0), key(2.0), key(4.0)],
            playing: true,
            ..Default::default()
        };
        anim.advance(1.5);
        let t = anim.transform(model).unwrap().w_axis.x;
        assert!((t - 3.0).abs() < 1e-5, "{t}");
        assert_eq!(anim.transform(other), None);
        anim.advance(1.0);
        assert!((anim.time - 0.5).abs() < 1e-5, "wrapped: {}", anim.time);
        anim.looping = false;
        anim.advance(10.0);
        assert!(!anim.playing);
        assert_eq!(
            anim.transform(model),
            key(4.0).transforms.get(&model).copied()
        );
    }

    #[test]
    fn trs_round_trip() {
        let trs = Trs {
            translation: Vec3::new(1.0, 2.0, 3.0),
            rotation: Quat::from_rotation_x(0.7),
            scale: Vec3::new(2.0, 1.0, 0.5),
        };
        let back = Trs::from_matrix(trs.matrix());
        assert!(back.translation.abs_diff_eq(trs.translation, 1e-5));
        assert!(back.scale.abs_diff_eq(trs.scale, 1e-5));
        assert!(back.rotation.abs_diff_eq(trs.rotation, 1e-5));
    }
}
