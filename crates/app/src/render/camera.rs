//! Turntable camera and CPU picking.

use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};
use halfedge::FaceId;

use super::{Model, Scene};

/// A turntable camera orbiting `target` about the world's up axis (`up`, +Y unless set).
///
/// Angles in radians; `azimuth` turns about the up axis (0 looks along −Z when +Y is up),
/// `elevation` lifts the eye above the target's horizontal plane and stays inside (−π/2, π/2)
/// so "up" is defined. The angles are those of a +Y-up world carried onto the real one by the
/// rotation that takes +Y to `up`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at and orbited about.
    pub target: Vec3,
    /// Rotation about +Y, radians.
    pub azimuth: f32,
    /// Angle above the horizontal, radians.
    pub elevation: f32,
    /// Eye-to-target distance, world units; positive.
    pub distance: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Radius of the fitted bounds; sets the near and far planes so depth precision is spent
    /// on the scene.
    pub scene_radius: f32,
    /// The world's up direction, a unit vector (+Y by default; +Z for most scans).
    pub up: Vec3,
}

const MAX_ELEVATION: f32 = std::f32::consts::FRAC_PI_2 - 1e-3;

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            azimuth: 0.5,
            elevation: 0.4,
            distance: 3.0,
            fov_y: 45f32.to_radians(),
            scene_radius: 1.0,
            up: Vec3::Y,
        }
    }
}

impl OrbitCamera {
    /// Eye position in world space.
    pub fn eye(&self) -> Vec3 {
        let (sa, ca) = self.azimuth.sin_cos();
        let (se, ce) = self.elevation.sin_cos();
        self.target + self.frame() * (self.distance * Vec3::new(ce * sa, se, ce * ca))
    }

    /// Looks at `point` from `direction` (towards the eye, any length), at `distance`: the
    /// azimuth and elevation that put the eye at `point + distance · direction`, as far as
    /// the elevation limit allows. The up axis stays.
    pub fn look_at_from(&mut self, point: Vec3, direction: Vec3, distance: f32) {
        let Some(d) = direction.try_normalize() else {
            return;
        };
        // In the +Y-up frame that `eye` turns by `frame`.
        let d = self.frame().inverse() * d;
        self.elevation =
            d.y.clamp(-1.0, 1.0)
                .asin()
                .clamp(-MAX_ELEVATION, MAX_ELEVATION);
        if d.x != 0.0 || d.z != 0.0 {
            self.azimuth = d.x.atan2(d.z).rem_euclid(std::f32::consts::TAU);
        }
        self.target = point;
        self.distance = distance.max(1e-6);
    }

    /// The rotation from a +Y-up world onto this one: the shortest one taking +Y onto `up`.
    fn frame(&self) -> glam::Quat {
        let up = self.up.try_normalize().unwrap_or(Vec3::Y);
        glam::Quat::from_rotation_arc(Vec3::Y, up)
    }

    /// Aims at the box `(min, max)` from the current direction, at the least distance from
    /// which all eight of its corners lie inside `fill` (a fraction, e.g. 0.9) of a view of
    /// `aspect` = width / height, both across and up: a tight framing, unlike
    /// [`OrbitCamera::fit`]'s bounding sphere.
    pub fn fit_view(&mut self, (min, max): (Vec3, Vec3), aspect: f32, fill: f32) {
        self.fit((min, max));
        let (right, up, forward) = self.basis();
        let ty = fill * (0.5 * self.fov_y).tan();
        let tx = ty * aspect.max(1e-3);
        let centre = 0.5 * (min + max);
        let mut distance: f32 = 1e-6;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            ) - centre;
            // Depth from the eye is distance + (corner · forward): the corner's offsets across
            // and up must stay within tx and ty times it.
            let along = corner.dot(forward);
            distance = distance
                .max(corner.dot(right).abs() / tx - along)
                .max(corner.dot(up).abs() / ty - along);
        }
        // Never inside the box: the near plane must stay in front of every corner.
        self.distance = distance.max(1e-3 * self.scene_radius);
    }

    /// Aims at the box `(min, max)` from the current direction, at a distance that shows all
    /// of it in a square view (the bounding sphere fits the vertical field of view).
    pub fn fit(&mut self, (min, max): (Vec3, Vec3)) {
        let radius = (0.5 * (max - min).length()).max(1e-6);
        self.target = 0.5 * (min + max);
        self.scene_radius = radius;
        self.distance = 1.05 * radius / (0.5 * self.fov_y).sin();
    }

    /// Turns by `dx` radians about the up axis and `dy` radians of elevation (drag right:
    /// look from the right; drag up: look from above).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.azimuth = (self.azimuth - dx).rem_euclid(std::f32::consts::TAU);
        self.elevation = (self.elevation + dy).clamp(-MAX_ELEVATION, MAX_ELEVATION);
    }

    /// [`OrbitCamera::orbit`] about `pivot` instead of the target: the eye and the target
    /// turn about it by the same rotation as the view, so `pivot` stays where it is on the
    /// screen.
    pub fn orbit_about(&mut self, pivot: Vec3, dx: f32, dy: f32) {
        let orientation = |c: &Self| {
            let (r, u, f) = c.basis();
            glam::Mat3::from_cols(r, u, -f)
        };
        let before = orientation(self);
        self.orbit(dx, dy);
        let turn = orientation(self) * before.transpose();
        self.target = pivot + turn * (self.target - pivot);
    }

    /// Depth of `point` in front of the eye, along the view direction.
    pub fn depth_of(&self, point: Vec3) -> f32 {
        let (_, _, forward) = self.basis();
        (point - self.eye()).dot(forward)
    }

    /// [`OrbitCamera::pan`] with the view's height measured at `depth` instead of at the
    /// target: a point at that depth under the cursor follows it one to one.
    pub fn pan_at_depth(&mut self, dx: f32, dy: f32, depth: f32) {
        let (right, up, _) = self.basis();
        let height = 2.0 * depth.max(1e-6) * (0.5 * self.fov_y).tan();
        self.target -= (right * dx + up * dy) * height;
    }

    /// Moves the target in the view plane; `dx`, `dy` are fractions of the view's height
    /// (a drag across the full height moves the scene by the visible height at the target).
    /// The scene follows the cursor: positive `dx` moves it right, positive `dy` up.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let (right, up, _) = self.basis();
        let height = 2.0 * self.distance * (0.5 * self.fov_y).tan();
        self.target -= (right * dx + up * dy) * height;
    }

    /// Scales the distance by `factor` (< 1 zooms in) about the point under `cursor_ndc` on
    /// the plane through the target facing the camera, which stays under the cursor.
    pub fn zoom_to(&mut self, cursor_ndc: Vec2, factor: f32, aspect: f32) {
        let factor = factor.clamp(1e-3, 1e3);
        let (origin, dir) = self.ray(cursor_ndc, aspect);
        let (_, _, forward) = self.basis();
        let denom = dir.dot(forward);
        let anchor = if denom.abs() > 1e-6 {
            origin + dir * ((self.target - origin).dot(forward) / denom)
        } else {
            self.target
        };
        // A homothety about the anchor keeps the view direction and the anchor's ray.
        self.target = anchor + (self.target - anchor) * factor;
        self.distance = (self.distance * factor).max(1e-6);
    }

    /// `(right, up, forward)` unit vectors of the view.
    fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(self.world_up()).normalize();
        let up = right.cross(forward);
        (right, up, forward)
    }

    fn world_up(&self) -> Vec3 {
        self.up.try_normalize().unwrap_or(Vec3::Y)
    }

    /// Near and far planes around the fitted scene, with the near plane never closer than a
    /// thousandth of the distance (depth precision) nor behind the eye.
    fn clip_planes(&self) -> (f32, f32) {
        let r = self.scene_radius.max(1e-6);
        let near = (self.distance - 2.0 * r)
            .max(self.distance * 1e-3)
            .max(1e-6);
        let far = self.distance + 2.0 * r;
        (near, far.max(near * 2.0))
    }

    /// View matrix (world to eye, right-handed, looking down −Z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, self.world_up())
    }

    /// Projection × view for a viewport of `aspect` = width / height (depth 0 near, 1 far).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.clip_planes();
        Mat4::perspective_rh(self.fov_y, aspect.max(1e-6), near, far) * self.view()
    }

    /// World-space ray `(origin, unit direction)` through `ndc` (x right, y up, in [−1, 1]).
    pub fn ray(&self, ndc: Vec2, aspect: f32) -> (Vec3, Vec3) {
        let inverse = self.view_proj(aspect).inverse();
        let near = inverse * glam::Vec4::new(ndc.x, ndc.y, 0.0, 1.0);
        let far = inverse * glam::Vec4::new(ndc.x, ndc.y, 1.0, 1.0);
        let (near, far) = (near.xyz() / near.w, far.xyz() / far.w);
        let origin = self.eye();
        (origin, (far - near).normalize())
    }
}

/// The visible face nearest the camera under `ndc`, as (model index, face), by brute-force
/// ray–triangle tests in each model's own space (O(faces), no allocation).
pub fn pick_face<M: AsRef<Model>>(
    scene: &Scene<M>,
    camera: &OrbitCamera,
    ndc: Vec2,
    aspect: f32,
) -> Option<(usize, FaceId)> {
    pick_point(scene, camera, ndc, aspect).map(|(m, f, _)| (m, f))
}

/// [`pick_face`] with the world-space point hit.
pub fn pick_point<M: AsRef<Model>>(
    scene: &Scene<M>,
    camera: &OrbitCamera,
    ndc: Vec2,
    aspect: f32,
) -> Option<(usize, FaceId, Vec3)> {
    let (origin, dir) = camera.ray(ndc, aspect);
    let mut best: Option<(f32, usize, FaceId)> = None;
    for (m, model) in scene
        .models
        .iter()
        .map(AsRef::as_ref)
        .enumerate()
        .filter(|(_, m)| m.visible)
    {
        // The same ray parameter t names the same point in both spaces, so hits of different
        // models compare directly.
        let to_model = model.transform.inverse();
        let o = to_model.transform_point3(origin);
        let d = to_model.transform_vector3(dir);
        let mesh = model.mesh();
        let positions = mesh.positions();
        for (f, tri) in mesh.triangles().iter().enumerate() {
            let [a, b, c] = tri.map(|v| positions[v as usize]);
            if let Some(t) = intersect_triangle(o, d, a, b, c)
                && best.is_none_or(|(bt, _, _)| t < bt)
            {
                best = Some((t, m, FaceId::new(f)));
            }
        }
    }
    best.map(|(t, m, f)| (m, f, origin + dir * t))
}

/// Möller–Trumbore, two-sided: the ray parameter of the hit with triangle `abc`, if t > 0.
#[inline]
fn intersect_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    #[test]
    fn look_at_from_puts_the_eye_along_the_direction() {
        for up in [Vec3::Y, Vec3::Z] {
            let mut camera = OrbitCamera {
                up,
                ..OrbitCamera::default()
            };
            let point = Vec3::new(1.0, -2.0, 0.5);
            let direction = Vec3::new(0.3, -0.5, 0.8);
            camera.look_at_from(point, direction, 4.0);
            let want = point + 4.0 * direction.normalize();
            assert!(
                (camera.eye() - want).length() < 1e-4,
                "{up}: {}",
                camera.eye()
            );
        }
    }

    use super::*;
    use crate::render::Model;
    use std::sync::Arc;

    fn quad_scene() -> Scene {
        // Two triangles making the unit square in z = 0, facing +Z.
        let positions = vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ];
        let (mesh, _) = halfedge::Mesh::from_triangles(positions, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        Scene {
            models: vec![Model::new("quad", Arc::new(mesh))],
            ..Scene::default()
        }
    }

    fn front_camera() -> OrbitCamera {
        OrbitCamera {
            azimuth: 0.0,
            elevation: 0.0,
            distance: 5.0,
            ..OrbitCamera::default()
        }
    }

    #[test]
    fn eye_and_projection_put_target_at_centre() {
        let cam = front_camera();
        assert!((cam.eye() - Vec3::new(0.0, 0.0, 5.0)).length() < 1e-5);
        let p = cam.view_proj(1.5).project_point3(Vec3::ZERO);
        assert!(p.x.abs() < 1e-5 && p.y.abs() < 1e-5 && (0.0..1.0).contains(&p.z));
    }

    #[test]
    fn ray_round_trips_through_projection() {
        let cam = OrbitCamera {
            azimuth: 1.0,
            elevation: 0.3,
            ..front_camera()
        };
        let ndc = Vec2::new(0.3, -0.6);
        let (o, d) = cam.ray(ndc, 1.7);
        let p = cam.view_proj(1.7).project_point3(o + d * 4.0);
        assert!((p.truncate() - ndc).length() < 1e-4, "{p:?}");
    }

    #[test]
    fn fit_shows_the_whole_box() {
        let mut cam = OrbitCamera::default();
        cam.fit((Vec3::splat(-2.0), Vec3::new(4.0, 2.0, 2.0)));
        let vp = cam.view_proj(1.0);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { -2.0 } else { 4.0 },
                if i & 2 == 0 { -2.0 } else { 2.0 },
                if i & 4 == 0 { -2.0 } else { 2.0 },
            );
            let p = vp.project_point3(c);
            assert!(
                p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z),
                "{c} -> {p}"
            );
        }
    }

    #[test]
    fn a_tight_fit_puts_the_extreme_corner_at_the_edge() {
        let (min, max) = (Vec3::new(-3.0, -1.0, -0.5), Vec3::new(3.0, 1.0, 0.5));
        for aspect in [0.6f32, 1.0, 1.8] {
            let mut cam = OrbitCamera::default();
            cam.fit_view((min, max), aspect, 0.9);
            let vp = cam.view_proj(aspect);
            let mut most: f32 = 0.0;
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { min.x } else { max.x },
                    if i & 2 == 0 { min.y } else { max.y },
                    if i & 4 == 0 { min.z } else { max.z },
                );
                let p = vp.project_point3(c);
                assert!((0.0..=1.0).contains(&p.z), "{c} in front: {p}");
                most = most.max(p.x.abs()).max(p.y.abs());
            }
            // Tight: the outermost corner sits at 90 % of the half-width or half-height.
            assert!((most - 0.9).abs() < 1e-3, "aspect {aspect}: {most}");
        }
    }

    #[test]
    fn orbiting_about_a_pivot_keeps_it_in_place() {
        let mut cam = front_camera();
        let pivot = Vec3::new(0.4, -0.3, 0.2);
        let before = cam.view_proj(1.5).project_point3(pivot);
        cam.orbit_about(pivot, 0.6, -0.3);
        let after = cam.view_proj(1.5).project_point3(pivot);
        assert!(
            (before - after).truncate().length() < 1e-4,
            "{before} {after}"
        );
        assert!(
            (cam.azimuth - front_camera().azimuth).abs() > 0.5,
            "it did turn"
        );
    }

    #[test]
    fn a_pan_moves_a_point_at_its_depth_with_the_cursor() {
        let mut cam = front_camera();
        let near_point = cam.eye() + (cam.target - cam.eye()) * 0.5;
        let before = cam.view_proj(1.0).project_point3(near_point);
        // A tenth of the view's height to the right: 0.2 in NDC, which spans 2 a height.
        cam.pan_at_depth(0.1, 0.0, cam.depth_of(near_point));
        let after = cam.view_proj(1.0).project_point3(near_point);
        assert!(
            ((after.x - before.x) - 0.2).abs() < 1e-4,
            "{before} {after}"
        );
        assert!((after.y - before.y).abs() < 1e-4);
    }

    #[test]
    fn with_z_up_the_world_z_axis_points_up_the_screen() {
        let cam = OrbitCamera {
            up: Vec3::Z,
            elevation: 0.0,
            ..OrbitCamera::default()
        };
        let vp = cam.view_proj(1.0);
        let (low, high) = (
            vp.project_point3(cam.target),
            vp.project_point3(cam.target + Vec3::Z * 0.5),
        );
        assert!(
            high.y - low.y > 0.1 && (high.x - low.x).abs() < 1e-4,
            "{low} {high}"
        );
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor() {
        let mut cam = OrbitCamera {
            azimuth: 0.7,
            elevation: -0.2,
            ..front_camera()
        };
        let (cursor, aspect) = (Vec2::new(0.5, 0.25), 1.3);
        let (o, d) = cam.ray(cursor, aspect);
        let (_, _, fwd) = cam.basis();
        let anchor = o + d * ((cam.target - o).dot(fwd) / d.dot(fwd));
        cam.zoom_to(cursor, 0.5, aspect);
        assert!((cam.distance - 2.5).abs() < 1e-5);
        let p = cam.view_proj(aspect).project_point3(anchor);
        assert!((p.truncate() - cursor).length() < 1e-4, "{p:?}");
    }

    #[test]
    fn orbit_clamps_elevation_and_pan_follows_the_cursor() {
        let mut cam = front_camera();
        cam.orbit(0.0, 10.0);
        assert!(cam.elevation < std::f32::consts::FRAC_PI_2);
        let mut cam = front_camera();
        cam.pan(0.1, 0.0);
        // Scene moves right means the target moves left (−X when looking down −Z).
        assert!(cam.target.x < 0.0 && cam.target.y.abs() < 1e-6);
        let p = cam.view_proj(1.0).project_point3(Vec3::ZERO);
        assert!((p.x - 0.2).abs() < 1e-4, "{p}");
    }

    #[test]
    fn picks_the_face_under_the_cursor_in_model_space() {
        let mut scene = quad_scene();
        let cam = front_camera();
        // Lower-right half of the square is face 0 ([0,1,2]), upper-left face 1.
        assert_eq!(
            pick_face(&scene, &cam, Vec2::new(0.1, -0.1), 1.0),
            Some((0, FaceId(0)))
        );
        assert_eq!(
            pick_face(&scene, &cam, Vec2::new(-0.1, 0.1), 1.0),
            Some((0, FaceId(1)))
        );
        assert_eq!(pick_face(&scene, &cam, Vec2::new(0.9, 0.9), 1.0), None);
        // Moved right by 10: the centre now misses, and a second copy in front wins.
        scene.models[0].transform = Mat4::from_translation(Vec3::new(10.0, 0.0, 0.0));
        assert_eq!(pick_face(&scene, &cam, Vec2::new(0.1, -0.1), 1.0), None);
        let mut near = scene.models[0].clone();
        near.transform = Mat4::from_translation(Vec3::new(0.0, 0.0, 1.0));
        scene.models.push(near.clone());
        near.transform = Mat4::IDENTITY;
        scene.models.push(near);
        assert_eq!(
            pick_face(&scene, &cam, Vec2::new(0.1, -0.1), 1.0),
            Some((1, FaceId(0)))
        );
        scene.models[1].visible = false;
        assert_eq!(
            pick_face(&scene, &cam, Vec2::new(0.1, -0.1), 1.0),
            Some((2, FaceId(0)))
        );
    }
}
