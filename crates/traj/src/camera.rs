//! A full camera model, as MEVA and VIRAT ship them: a KRTD file (KWIVER's
//! `read_krtd_file`) of the intrinsics `K`, the rotation `R`, the translation `t` and the
//! lens distortion. A world point `X` (metres, the ground is `z = 0`) is seen at
//! `K · distort(x / z)` where `x = R·X + t`; the distortion is OpenCV's and KWIVER's
//! (`k1 k2 p1 p2 k3`, any prefix of them, missing ones zero).
//!
//! A pixel reaches the ground backwards: undistorted, cast as a ray from the camera's
//! centre `C = −Rᵀ·t`, and intersected with `z = 0` in front of the camera. With the
//! vertical known, a box also has a height: the one of the vertical segment on its foot
//! point that the box's top centre looks at. A height far from a person's says the model
//! (or the box) is wrong.

use std::path::Path;

use glam::{DMat3, DVec2, DVec3};

use crate::{Error, Vec2};

/// A camera: intrinsics, pose and distortion.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    /// `K`, row-major: `fx s cx / 0 fy cy / 0 0 1`.
    pub k: [f64; 9],
    /// `R`, row-major: world to camera.
    pub r: [f64; 9],
    /// `t`: the world's origin in camera coordinates.
    pub t: [f64; 3],
    /// `k1 k2 p1 p2 k3` (as many as the file gives; none: no distortion).
    pub distortion: Vec<f64>,
}

/// Fixed-point steps of the undistortion (converges in a handful for real lenses).
const UNDISTORT_STEPS: usize = 30;

impl Camera {
    /// The camera of these numbers, refused (with the reason) when `K` is not a camera's,
    /// `R` is not a rotation or the camera sits on the ground plane.
    pub fn new(
        k: [f64; 9],
        r: [f64; 9],
        t: [f64; 3],
        distortion: Vec<f64>,
    ) -> Result<Self, String> {
        let all = k.iter().chain(&r).chain(&t).chain(&distortion);
        if all.clone().any(|v| !v.is_finite()) {
            return Err("every number of a camera model must be finite".to_owned());
        }
        if distortion.len() > 8 {
            return Err(format!(
                "at most 8 distortion coefficients (k1 k2 p1 p2 k3 k4 k5 k6), found {}",
                distortion.len()
            ));
        }
        if !(k[0] > 0.0 && k[4] > 0.0) || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
            return Err(format!(
                "K must be `fx s cx / 0 fy cy / 0 0 1` with fx, fy > 0, found {k:?}"
            ));
        }
        let c = Self {
            k,
            r,
            t,
            distortion,
        };
        let rm = c.rotation();
        let off = (rm * rm.transpose() - DMat3::IDENTITY)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        if off > 1e-6 || rm.determinant() < 0.0 {
            return Err(format!(
                "R is not a rotation (R·Rᵀ is off the identity by {off:.1e}, det {:.3})",
                rm.determinant()
            ));
        }
        if c.centre().z.abs() < 1e-9 {
            return Err("the camera's centre is on the ground plane z = 0".to_owned());
        }
        Ok(c)
    }

    fn rotation(&self) -> DMat3 {
        DMat3::from_cols_array(&self.r).transpose()
    }

    /// The camera's centre in the world, `−Rᵀ·t`.
    pub fn centre(&self) -> DVec3 {
        -(self.rotation().transpose() * DVec3::from_array(self.t))
    }

    fn distort(&self, p: DVec2) -> DVec2 {
        let d = |i: usize| self.distortion.get(i).copied().unwrap_or(0.0);
        let r2 = p.length_squared();
        let radial = (1.0 + d(0) * r2 + d(1) * r2 * r2 + d(4) * r2 * r2 * r2)
            / (1.0 + d(5) * r2 + d(6) * r2 * r2 + d(7) * r2 * r2 * r2);
        let (x, y) = (p.x, p.y);
        DVec2::new(
            x * radial + 2.0 * d(2) * x * y + d(3) * (r2 + 2.0 * x * x),
            y * radial + d(2) * (r2 + 2.0 * y * y) + 2.0 * d(3) * x * y,
        )
    }

    /// The undistorted normalised coordinates of pixel (`col`, `row`).
    fn normalised(&self, col: f64, row: f64) -> DVec2 {
        let k = &self.k;
        let y = (row - k[5]) / k[4];
        let x = (col - k[2] - k[1] * y) / k[0];
        let seen = DVec2::new(x, y);
        if self.distortion.iter().all(|d| *d == 0.0) {
            return seen;
        }
        // distort(u) = seen, by fixed point: u ← u + (seen − distort(u)).
        let mut u = seen;
        for _ in 0..UNDISTORT_STEPS {
            u += seen - self.distort(u);
        }
        u
    }

    /// The ray through pixel (`col`, `row`), a world direction from [`Camera::centre`].
    fn ray(&self, col: f64, row: f64) -> DVec3 {
        let n = self.normalised(col, row);
        self.rotation().transpose() * DVec3::new(n.x, n.y, 1.0)
    }

    /// The ground point under pixel (`col`, `row`), metres; `None` where its ray does not
    /// meet the ground in front of the camera (on or above the horizon).
    pub fn ground(&self, col: f64, row: f64) -> Option<Vec2> {
        let (c, d) = (self.centre(), self.ray(col, row));
        let lambda = -c.z / d.z;
        if !(lambda > 0.0 && lambda.is_finite()) {
            return None;
        }
        let p = c + lambda * d;
        Some(Vec2::new(p.x, p.y)).filter(|p| p.is_finite())
    }

    /// Where world point `p` is seen, (col, row); `None` behind the camera.
    pub fn project(&self, p: DVec3) -> Option<(f64, f64)> {
        let x = self.rotation() * p + DVec3::from_array(self.t);
        if !(x.z > 0.0) {
            return None;
        }
        let d = self.distort(DVec2::new(x.x / x.z, x.y / x.z));
        let k = &self.k;
        Some((k[0] * d.x + k[1] * d.y + k[2], k[4] * d.y + k[5]))
    }

    /// The height, metres, of a person standing at the ground point under (`col`,
    /// `foot_row`) whose head is seen at row `top_row` of the same column: the point of
    /// the vertical through the foot nearest the top's ray.
    pub fn height(&self, col: f64, foot_row: f64, top_row: f64) -> Option<f64> {
        let g = self.ground(col, foot_row)?;
        let (c, d) = (self.centre(), self.ray(col, top_row).normalize());
        // Nearest points of c + λ·d and (g, 0) + h·z: solve the 2×2 normal equations.
        let w = c - DVec3::new(g.x, g.y, 0.0);
        let (a, b, e) = (d.dot(d), d.z, 1.0);
        let (p, q) = (d.dot(w), w.z);
        let det = a * e - b * b;
        if det.abs() < 1e-12 {
            return None;
        }
        let h = (a * q - b * p) / det;
        h.is_finite().then_some(h)
    }
}

/// Reads a KRTD file: `K` (3 lines of 3), `R` (3 lines of 3), `t` (3 numbers), then the
/// distortion coefficients (none to 8), blank lines and `#` comments between them.
pub fn read_krtd(path: &Path) -> Result<Camera, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_krtd(path, &text)
}

/// A KRTD camera from its text; `path` names it in errors.
pub fn parse_krtd(path: &Path, text: &str) -> Result<Camera, Error> {
    let mut values: Vec<(f64, u64)> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        for tok in line.split_whitespace() {
            let v: f64 = tok.parse().map_err(|_| Error::Malformed {
                path: path.to_path_buf(),
                line: k as u64 + 1,
                message: format!("`{tok}` is not a number (a KRTD file is K, R, t, distortion)"),
            })?;
            values.push((v, k as u64 + 1));
        }
    }
    if values.len() < 21 {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            message: format!(
                "a KRTD camera is K (9 numbers), R (9) and t (3), then distortion; found {} numbers",
                values.len()
            ),
        });
    }
    let v: Vec<f64> = values.iter().map(|(v, _)| *v).collect();
    let k: [f64; 9] = v[0..9].try_into().unwrap_or_default();
    let r: [f64; 9] = v[9..18].try_into().unwrap_or_default();
    let t: [f64; 3] = v[18..21].try_into().unwrap_or_default();
    Camera::new(k, r, t, v[21..].to_vec()).map_err(|message| Error::Invalid {
        path: path.to_path_buf(),
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A camera 6 m up, 10 m back from the origin along −y, pitched down 30°, looking
    /// along +y, with a 1000-pixel focal length and a 1280 × 720 image.
    pub(crate) fn camera(distortion: Vec<f64>) -> Camera {
        let pitch = 30f64.to_radians();
        // Camera axes in the world: x right = +x; z forward = (0, cos, −sin); y down.
        let zc = DVec3::new(0.0, pitch.cos(), -pitch.sin());
        let xc = DVec3::X;
        let yc = zc.cross(xc);
        let r = DMat3::from_cols(xc, yc, zc).transpose();
        let centre = DVec3::new(0.0, -10.0, 6.0);
        let t = -(r * centre);
        Camera::new(
            [1000.0, 0.0, 640.0, 0.0, 1000.0, 360.0, 0.0, 0.0, 1.0],
            r.transpose().to_cols_array(),
            t.to_array(),
            distortion,
        )
        .unwrap()
    }

    #[test]
    fn a_ground_point_seen_comes_back_and_a_person_is_as_tall_as_they_are() {
        for d in [vec![], vec![-0.2, 0.05, 0.001, -0.002, 0.01]] {
            let c = camera(d);
            assert!((c.centre() - DVec3::new(0.0, -10.0, 6.0)).length() < 1e-9);
            for p in [
                DVec2::new(0.0, 0.0),
                DVec2::new(2.5, 4.0),
                DVec2::new(-3.0, -2.0),
            ] {
                let (col, row) = c.project(p.extend(0.0)).unwrap();
                let back = c.ground(col, row).unwrap();
                assert!((back - p).length() < 1e-7, "{p} → ({col}, {row}) → {back}");
                let (hc, top) = c.project(p.extend(1.75)).unwrap();
                // The head is seen in (nearly) the same column: the camera does not roll.
                assert!((hc - col).abs() < 30.0, "{hc} vs {col}");
                let h = c.height(col, row, top).unwrap();
                assert!((h - 1.75).abs() < 0.05, "{h}");
            }
            // Above the horizon: no ground.
            assert_eq!(c.ground(640.0, -2000.0), None);
        }
    }

    #[test]
    fn a_krtd_file_is_read_and_a_wrong_one_named() {
        let c = camera(vec![-0.1, 0.01]);
        let mut text = String::new();
        for row in c.k.chunks(3).chain(c.r.chunks(3)) {
            text.push_str(&format!("{} {} {}\n", row[0], row[1], row[2]));
        }
        text.push_str(&format!(
            "\n{} {} {}\n\n-0.1 0.01\n",
            c.t[0], c.t[1], c.t[2]
        ));
        let p = Path::new("cam.krtd");
        assert_eq!(parse_krtd(p, &text).unwrap(), c);
        let e = parse_krtd(p, "1 0 0\n0 1 0\nx 0 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cam.krtd:3:") && e.contains("`x`"), "{e}");
        let e = parse_krtd(p, "1 0 0 0 1 0 0 0 1").unwrap_err().to_string();
        assert!(e.contains("found 9 numbers"), "{e}");
        // R scaled by 2 is not a rotation.
        let r2: Vec<String> = c.r.iter().map(|v| (2.0 * v).to_string()).collect();
        let bad = format!("1000 0 640 0 1000 360 0 0 1 {} 0 0 5", r2.join(" "));
        let e = parse_krtd(p, &bad).unwrap_err().to_string();
        assert!(e.contains("not a rotation"), "{e}");
    }
}
