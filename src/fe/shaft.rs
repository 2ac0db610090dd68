//! The rotating Timoshenko shaft element: two nodes, four lateral DOFs per node
//! `[x, y, θx, θy]`, with shear (Cowper's coefficient), rotary inertia and gyroscopic terms
//! each switchable, a constant axial force (geometric stiffness), a constant torque (the
//! non-symmetric [`ShaftElement::torque_stiffness`], ROSS 3.0.0's form) and viscous internal
//! (rotating-frame) damping.
//!
//! # Matrices
//!
//! Each bending plane is the classical Timoshenko beam with the shear parameter
//! φ = 12 E I / (κ G A L²) (Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*,
//! 2010, §5.4, eqs. 5.88–5.93; Nelson, *A finite rotating shaft element using Timoshenko beam
//! theory*, J. Mech. Des. 102, 1980): stiffness K, translational mass M_T, rotary inertia M_R
//! and the gyroscopic matrix G = 2 M_R arranged skew between the planes. The x–z plane uses
//! `(x, θy)` (θy = ∂x/∂z), the y–z plane `(y, −θx)` (θx = −∂y/∂z), so that a disk's polar
//! inertia enters as `G[θx, θy] = +Ip`, `G[θy, θx] = −Ip` and forward whirl stiffens.
//!
//! The shear coefficient of a hollow circular section is Cowper's (J. Appl. Mech. 33, 1966):
//! κ = 6 (1 + ν)(1 + m²)² / [(7 + 6ν)(1 + m²)² + (20 + 12ν) m²], m = d_i / d_o,
//! with ν = E / (2G) − 1.
//!
//! The axial force P [N] (tension positive) adds the geometric stiffness P ∫ N'ᵀ N' dz of the
//! deflection shape functions N, which with Nelson's Timoshenko functions is, per plane,
//! P / (30 L (1 + φ)²) [k10, 3L, −k10, 3L; 3L, k12, −3L, −k13; −k10, −3L, k10, −3L;
//! 3L, −k13, −3L, k12], k10 = 36 + 60φ + 30φ², k12 = (4 + 5φ + 2.5φ²) L²,
//! k13 = (1 + 5φ + 2.5φ²) L² (ROSS 3.0.0's `ShaftElement.K`, the same form; checked against the
//! quadrature of ∫ N'ᵀ N' in the tests below). With φ = 0 (no shear) it is the Euler–Bernoulli
//! consistent geometric stiffness P / (30 L) [36, 3L, −36, 3L; 3L, 4L², −3L, −L²; …]
//! (Przemieniecki 1968), which makes P = −π² E I / L² the buckling load of a pinned span in
//! the limit of a fine mesh. A tapered element uses its mid-element φ, as ROSS.
//!
//! Proportional (Rayleigh) damping α [1/s], β [s] (ROSS `alpha`, `beta`) adds the element
//! damping C_e = α M_e + β K_e, with M_e the full element mass (translational, rotary, and the
//! axial and torsional terms when the rotor has those DOFs) and K_e the full stiffness
//! (bending, geometric, axial, torsional), as ROSS 3.0.0's `ShaftElement.C`. It is
//! **stationary** damping: it enters C in the fixed frame and has no circulatory term, as if
//! the damping acted on the absolute velocities (structure, foundation, a damped model of
//! losses that do not rotate with the shaft). It therefore never destabilises a rotor, unlike
//! the rotating internal damping below (`internal_damping`), whose fixed-frame form carries the
//! circulatory Ω η K_c. On a non-rotating, otherwise undamped rotor whose stiffness is the
//! shafts' (no bearings), C = α M + β K is classical and mode k has ζ_k = α / (2ω_k) + β ω_k / 2.
//!
//! Viscous internal damping η [s] acts in the rotating frame as a force −η K ξ̇ on the rotating
//! coordinates ξ. In the fixed frame it becomes the damping η K and the circulatory stiffness
//! Ω η K_c, K_c = [0, K_p; −K_p, 0] between the planes (Zorzi & Nelson, *Finite element
//! simulation of rotor-bearing systems with internal damping*, J. Eng. Power 99, 1977): the
//! mechanism of supercritical instability, Ω_th = ω_n (1 + c_e / c_i) on a Jeffcott rotor.
//!
//! # Tapered elements
//!
//! An element may be conical: outer and inner diameters vary linearly from the left end
//! (`outer_diameter`, `inner_diameter`) to the right end (`outer_diameter_right`,
//! `inner_diameter_right`), so A(z) is quadratic and I(z) quartic in z. A tapered element keeps
//! the interpolation of the uniform one — Nelson's Timoshenko shape functions N(ξ) for the
//! deflection and Ψ(ξ) for the section rotation, with one shear parameter φ per element — and
//! integrates the energies with the varying section by 5-point Gauss–Legendre quadrature,
//! exact for these polynomial integrands (degree ≤ 8):
//!
//! M_T = ∫ ρ A(z) Nᵀ N dz, M_R = ∫ ρ I(z) Ψᵀ Ψ dz, G = 2 M_R (skew),
//! K = ∫ E I(z) Ψ'ᵀ Ψ' dz + ∫ κ G A(z) γᵀ γ dz, γ = N' − Ψ (constant along the element).
//!
//! **Choice of φ and κ** (ROSS's conical element, after Genta & Gugliotta, *A conical element
//! for finite element rotor dynamics*, J. Sound Vib. 120, 1988): the section at mid-element
//! defines φ = 12 E I(L/2) / (κ G A(L/2) L²), with Cowper's κ of the mid-element diameter
//! ratio (mean inner / mean outer diameter); the shear stiffness in the energy is κ G A(z)
//! with that κ. This reproduces ROSS's closed-form conical matrices and, for equal ends, the
//! uniform closed forms above. The geometric stiffness of the axial force does not depend on
//! the section and is the same as for a uniform element; the internal damping uses the
//! tapered K.
//!
//! # Axial and torsional DOFs
//!
//! With a rotor's optional axial and torsional DOFs (`DofSet::LateralAxialTorsional`) each node
//! also has the axial displacement z and the twist θz. The element is then a bar and a torsion
//! rod with linear shape functions N = [1 − ξ, ξ] (Przemieniecki 1968, §5; Friswell et al.
//! 2010, §4.4): consistent mass ρ A L / 6 [2, 1; 1, 2] and stiffness E A / L [1, −1; −1, 1]
//! on (z1, z2), and the same with the polar moment J_p = π (D⁴ − d⁴) / 32 = 2 I and G on
//! (θz1, θz2). These are ROSS 3.0.0's axial and torsional terms of its 12 × 12 element
//! (`ShaftElement.M`, `.K`: consistent, no coupling to the lateral DOFs, no gyroscopic or
//! shear terms, and the proportional `alpha M + beta K` damping, which whirl adds as well). A tapered element
//! integrates ∫ ρ A(z) Nᵀ N dz, ∫ E A(z) N'ᵀ N' dz (and J_p) by the same 5-point Gauss
//! quadrature as its lateral matrices, exact here; ROSS instead takes the mean of the two end
//! sections, which differs for conical elements by O((Δd / d)²). The viscous internal damping
//! η adds η K_a and η K_t: z and θz are the same in the rotating and the fixed frame, so there
//! is no circulatory term.

use nalgebra::SMatrix;

/// 8 × 8 element matrix over `[x1, y1, θx1, θy1, x2, y2, θx2, θy2]`.
pub type Mat8 = SMatrix<f64, 8, 8>;
/// 2 × 2 element matrix over `[z1, z2]` (axial) or `[θz1, θz2]` (torsion).
pub type Mat2 = SMatrix<f64, 2, 2>;
pub(crate) type Mat4 = SMatrix<f64, 4, 4>;

/// An isotropic, linear-elastic shaft material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Density ρ [kg/m³].
    pub density: f64,
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Shear modulus G [Pa].
    pub shear_modulus: f64,
}

impl Material {
    /// Poisson's ratio ν = E / (2 G) − 1.
    pub fn poisson(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }
}

/// Which physical effects the element keeps (all on by default, as in ROSS's
/// `shear_effects`, `rotary_inertia`, `gyroscopic`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShaftEffects {
    /// Shear deformation (Timoshenko); off gives Euler–Bernoulli.
    pub shear: bool,
    /// Rotary inertia of the cross-sections.
    pub rotary_inertia: bool,
    /// Gyroscopic coupling.
    pub gyroscopic: bool,
}

impl Default for ShaftEffects {
    fn default() -> Self {
        ShaftEffects {
            shear: true,
            rotary_inertia: true,
            gyroscopic: true,
        }
    }
}

/// A rotating shaft element, uniform or tapered (ROSS `ShaftElement` with
/// `shear_method_calc = "cowper"`; `odl`, `idl`, `odr`, `idr` are the diameters at the left
/// and right ends).
#[derive(Clone, Debug, PartialEq)]
pub struct ShaftElement {
    /// Length L [m].
    pub length: f64,
    /// Outer diameter at the left node [m].
    pub outer_diameter: f64,
    /// Inner diameter at the left node [m] (0 for a solid shaft).
    pub inner_diameter: f64,
    /// Outer diameter at the right node [m] (equal to `outer_diameter` when uniform).
    pub outer_diameter_right: f64,
    /// Inner diameter at the right node [m] (equal to `inner_diameter` when uniform).
    pub inner_diameter_right: f64,
    /// The material.
    pub material: Material,
    /// Shear, rotary inertia, gyroscopic switches.
    pub effects: ShaftEffects,
    /// Constant axial force P [N], tension positive (ROSS `axial_force`).
    pub axial_force: f64,
    /// Constant torque T [N·m] carried by the element (ROSS `torque`): the non-symmetric
    /// stiffness [`ShaftElement::torque_stiffness`].
    pub torque: f64,
    /// Viscous internal damping η [s]: rotating-frame damping η K.
    pub internal_damping: f64,
    /// Mass-proportional damping factor α [1/s] (ROSS `alpha`): stationary damping α M_e.
    pub alpha: f64,
    /// Stiffness-proportional damping factor β [s] (ROSS `beta`): stationary damping β K_e
    /// (K_e with the geometric stiffness).
    pub beta: f64,
}

impl ShaftElement {
    /// A uniform element with every effect on, no axial force and no internal damping.
    pub fn new(length: f64, outer_diameter: f64, inner_diameter: f64, material: Material) -> Self {
        ShaftElement::tapered(
            length,
            outer_diameter,
            inner_diameter,
            outer_diameter,
            inner_diameter,
            material,
        )
    }

    /// A conical element: diameters `outer_left`, `inner_left` at the left node and
    /// `outer_right`, `inner_right` at the right node, varying linearly; every effect on, no
    /// axial force and no internal damping.
    pub fn tapered(
        length: f64,
        outer_left: f64,
        inner_left: f64,
        outer_right: f64,
        inner_right: f64,
        material: Material,
    ) -> Self {
        ShaftElement {
            length,
            outer_diameter: outer_left,
            inner_diameter: inner_left,
            outer_diameter_right: outer_right,
            inner_diameter_right: inner_right,
            material,
            effects: ShaftEffects::default(),
            axial_force: 0.0,
            torque: 0.0,
            internal_damping: 0.0,
            alpha: 0.0,
            beta: 0.0,
        }
    }

    /// Whether both ends have the same section (then the closed-form matrices are used).
    pub fn is_uniform(&self) -> bool {
        self.outer_diameter_right == self.outer_diameter
            && self.inner_diameter_right == self.inner_diameter
    }

    /// Outer and inner diameters [m] at the fraction `xi` ∈ [0, 1] of the length.
    pub fn diameters_at(&self, xi: f64) -> (f64, f64) {
        (
            self.outer_diameter + (self.outer_diameter_right - self.outer_diameter) * xi,
            self.inner_diameter + (self.inner_diameter_right - self.inner_diameter) * xi,
        )
    }

    /// Cross-section area A(ξ) [m²] at the fraction `xi` of the length.
    pub fn area_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        std::f64::consts::PI / 4.0 * (o * o - i * i)
    }

    /// Second moment of area I(ξ) [m⁴] about a diameter at the fraction `xi` of the length.
    pub fn second_moment_at(&self, xi: f64) -> f64 {
        let (o, i) = self.diameters_at(xi);
        std::f64::consts::PI / 64.0 * (o.powi(4) - i.powi(4))
    }

    /// Cross-section area A [m²]; for a tapered element the mean (1/L) ∫ A dz, so that
    /// ρ A L is the mass of the frustum.
    pub fn area(&self) -> f64 {
        if self.is_uniform() {
            return self.area_at(0.0);
        }
        let sq = |a: f64, b: f64| a * a + a * b + b * b;
        std::f64::consts::PI / 12.0
            * (sq(self.outer_diameter, self.outer_diameter_right)
                - sq(self.inner_diameter, self.inner_diameter_right))
    }

    /// Second moment of area I [m⁴] about a diameter; for a tapered element the mean
    /// (1/L) ∫ I dz.
    pub fn second_moment(&self) -> f64 {
        if self.is_uniform() {
            return self.second_moment_at(0.0);
        }
        let q =
            |a: f64, b: f64| a.powi(4) + a.powi(3) * b + a * a * b * b + a * b.powi(3) + b.powi(4);
        std::f64::consts::PI / 320.0
            * (q(self.outer_diameter, self.outer_diameter_right)
                - q(self.inner_diameter, self.inner_diameter_right))
    }

    /// Polar moment of area J_p(ξ) = 2 I(ξ) [m⁴] at the fraction `xi` of the length.
    pub fn polar_moment_at(&self, xi: f64) -> f64 {
        2.0 * self.second_moment_at(xi)
    }

    /// `∫ s(z) Nᵀ N dz` and `∫ s(z) N'ᵀ N' dz` for the linear shape functions N = [1 − ξ, ξ]
    /// with the section property `s(ξ)` (A or J_p): closed form when uniform, otherwise by
    /// 5-point Gauss–Legendre quadrature (exact for s of degree ≤ 7).
    fn bar_integrals(&self, s: impl Fn(f64) -> f64) -> (Mat2, Mat2) {
        let l = self.length;
        if self.is_uniform() {
            let v = s(0.0);
            return (
                Mat2::new(2.0, 1.0, 1.0, 2.0) * (v * l / 6.0),
                Mat2::new(1.0, -1.0, -1.0, 1.0) * (v / l),
            );
        }
        let mut m = Mat2::zeros();
        for (&t, &w) in GAUSS_T.iter().zip(&GAUSS_W) {
            let x = 0.5 * (1.0 + t);
            let wl = 0.5 * w * l * s(x);
            let n = nalgebra::Vector2::new(1.0 - x, x);
            m += n * n.transpose() * wl;
        }
        let mean = GAUSS_T
            .iter()
            .zip(&GAUSS_W)
            .map(|(&t, &w)| 0.5 * w * s(0.5 * (1.0 + t)))
            .sum::<f64>();
        (m, Mat2::new(1.0, -1.0, -1.0, 1.0) * (mean / l))
    }

    /// Axial (bar) mass ρ ∫ A Nᵀ N dz [kg] over `[z1, z2]` (ρ A L / 6 [2, 1; 1, 2] uniform).
    pub fn axial_mass(&self) -> Mat2 {
        self.bar_integrals(|x| self.area_at(x)).0 * self.material.density
    }

    /// Axial stiffness E ∫ A N'ᵀ N' dz [N/m] over `[z1, z2]` (E A / L [1, −1; −1, 1] uniform).
    pub fn axial_stiffness(&self) -> Mat2 {
        self.bar_integrals(|x| self.area_at(x)).1 * self.material.youngs_modulus
    }

    /// Torsional inertia ρ ∫ J_p Nᵀ N dz [kg·m²] over `[θz1, θz2]`.
    pub fn torsional_mass(&self) -> Mat2 {
        self.bar_integrals(|x| self.polar_moment_at(x)).0 * self.material.density
    }

    /// Torsional stiffness G ∫ J_p N'ᵀ N' dz [N·m/rad] over `[θz1, θz2]`.
    pub fn torsional_stiffness(&self) -> Mat2 {
        self.bar_integrals(|x| self.polar_moment_at(x)).1 * self.material.shear_modulus
    }

    /// Mass [kg] (of the frustum when tapered).
    pub fn mass_total(&self) -> f64 {
        self.material.density * self.area() * self.length
    }

    /// Cowper's shear coefficient κ of the hollow circular section (at mid-element: mean
    /// inner over mean outer diameter, as ROSS).
    pub fn shear_coefficient(&self) -> f64 {
        let (o, i) = self.diameters_at(0.5);
        cowper(self.material.poisson(), i / o)
    }

    /// Shear parameter φ = 12 E I / (κ G A L²) of the mid-element section (0 when shear is
    /// off).
    pub fn phi(&self) -> f64 {
        if !self.effects.shear {
            return 0.0;
        }
        let m = &self.material;
        12.0 * m.youngs_modulus * self.second_moment_at(0.5)
            / (self.shear_coefficient() * m.shear_modulus * self.area_at(0.5) * self.length.powi(2))
    }

    /// Bending stiffness of one plane over `(w1, s1, w2, s2)`.
    fn plane_stiffness(&self) -> Mat4 {
        self.plane_stiffness_for(self.second_moment())
    }

    /// Bending stiffness of a plane whose second moment is `i` [m⁴] (shear parameter from
    /// `i`, Cowper's κ of the circular section). For a tapered element, E I(z) and φ are
    /// scaled by `i / second_moment()`.
    pub(crate) fn plane_stiffness_for(&self, i: f64) -> Mat4 {
        if !self.is_uniform() {
            return self.plane_quadrature(i / self.second_moment()).2;
        }
        let l = self.length;
        let phi = self.phi() * i / self.second_moment();
        let c = self.material.youngs_modulus * i / ((1.0 + phi) * l.powi(3));
        let l2 = l * l;
        Mat4::from_row_slice(&[
            12.0,
            6.0 * l,
            -12.0,
            6.0 * l,
            6.0 * l,
            (4.0 + phi) * l2,
            -6.0 * l,
            (2.0 - phi) * l2,
            -12.0,
            -6.0 * l,
            12.0,
            -6.0 * l,
            6.0 * l,
            (2.0 - phi) * l2,
            -6.0 * l,
            (4.0 + phi) * l2,
        ]) * c
    }

    /// Translational mass of one plane.
    fn plane_translational_mass(&self) -> Mat4 {
        if !self.is_uniform() {
            return self.plane_quadrature(1.0).0;
        }
        let l = self.length;
        let p = self.phi();
        let c = self.material.density * self.area() * l / (840.0 * (1.0 + p).powi(2));
        let m11 = 312.0 + 588.0 * p + 280.0 * p * p;
        let m12 = (44.0 + 77.0 * p + 35.0 * p * p) * l;
        let m13 = 108.0 + 252.0 * p + 140.0 * p * p;
        let m14 = -(26.0 + 63.0 * p + 35.0 * p * p) * l;
        let m22 = (8.0 + 14.0 * p + 7.0 * p * p) * l * l;
        let m24 = -(6.0 + 14.0 * p + 7.0 * p * p) * l * l;
        Mat4::from_row_slice(&[
            m11, m12, m13, m14, //
            m12, m22, -m14, m24, //
            m13, -m14, m11, -m12, //
            m14, m24, -m12, m22,
        ]) * c
    }

    /// Rotary inertia of one plane (zero when switched off).
    fn plane_rotary_mass(&self) -> Mat4 {
        if !self.is_uniform() {
            return self.plane_quadrature(1.0).1;
        }
        let l = self.length;
        let p = self.phi();
        let c = self.material.density * self.second_moment() / (30.0 * (1.0 + p).powi(2) * l);
        let r12 = (3.0 - 15.0 * p) * l;
        let r22 = (4.0 + 5.0 * p + 10.0 * p * p) * l * l;
        let r24 = (-1.0 - 5.0 * p + 5.0 * p * p) * l * l;
        Mat4::from_row_slice(&[
            36.0, r12, -36.0, r12, //
            r12, r22, -r12, r24, //
            -36.0, -r12, 36.0, -r12, //
            r12, r24, -r12, r22,
        ]) * c
    }

    /// Plane matrices `(M_T, M_R, K)` by 5-point Gauss–Legendre quadrature of the energies
    /// with the section varying along the element (bending stiffness E I(z) and φ scaled by
    /// `scale`). Exact (to rounding) for linearly varying diameters.
    fn plane_quadrature(&self, scale: f64) -> (Mat4, Mat4, Mat4) {
        const T: [f64; 5] = GAUSS_T;
        const W: [f64; 5] = GAUSS_W;
        let l = self.length;
        let p = self.phi() * scale;
        let m = &self.material;
        let d = 1.0 + p;
        // κ G from the mid-element section, consistent with φ.
        let kga_per_a = if p > 0.0 {
            12.0 * m.youngs_modulus * self.second_moment_at(0.5) * scale
                / (p * self.area_at(0.5) * l * l)
        } else {
            0.0
        };
        let mut mt = Mat4::zeros();
        let mut mr = Mat4::zeros();
        let mut k = Mat4::zeros();
        for (&t, &w) in T.iter().zip(&W) {
            let x = 0.5 * (1.0 + t);
            let wl = 0.5 * w * l;
            let n = nalgebra::Vector4::new(
                (1.0 - 3.0 * x * x + 2.0 * x.powi(3) + p * (1.0 - x)) / d,
                l * (x - 2.0 * x * x + x.powi(3) + 0.5 * p * (x - x * x)) / d,
                (3.0 * x * x - 2.0 * x.powi(3) + p * x) / d,
                l * (-x * x + x.powi(3) - 0.5 * p * (x - x * x)) / d,
            );
            let dn = nalgebra::Vector4::new(
                (-6.0 * x + 6.0 * x * x - p) / (d * l),
                (1.0 - 4.0 * x + 3.0 * x * x + 0.5 * p * (1.0 - 2.0 * x)) / d,
                (6.0 * x - 6.0 * x * x + p) / (d * l),
                (-2.0 * x + 3.0 * x * x - 0.5 * p * (1.0 - 2.0 * x)) / d,
            );
            let psi = nalgebra::Vector4::new(
                6.0 * (x * x - x) / (d * l),
                (1.0 - 4.0 * x + 3.0 * x * x + p * (1.0 - x)) / d,
                -6.0 * (x * x - x) / (d * l),
                (-2.0 * x + 3.0 * x * x + p * x) / d,
            );
            let dpsi = nalgebra::Vector4::new(
                6.0 * (2.0 * x - 1.0) / (d * l * l),
                (-4.0 + 6.0 * x - p) / (d * l),
                -6.0 * (2.0 * x - 1.0) / (d * l * l),
                (-2.0 + 6.0 * x + p) / (d * l),
            );
            let gamma = dn - psi;
            let (a, i) = (self.area_at(x), self.second_moment_at(x));
            mt += n * n.transpose() * (wl * m.density * a);
            mr += psi * psi.transpose() * (wl * m.density * i);
            k += dpsi * dpsi.transpose() * (wl * m.youngs_modulus * i * scale);
            k += gamma * gamma.transpose() * (wl * kga_per_a * a);
        }
        (mt, mr, k)
    }

    /// The mass matrix by quadrature of the energy integral (what a tapered element uses;
    /// for a uniform element it equals [`ShaftElement::mass`] to rounding).
    pub fn mass_quadrature(&self) -> Mat8 {
        let (mt, mr, _) = self.plane_quadrature(1.0);
        if self.effects.rotary_inertia {
            planes_symmetric(&(mt + mr))
        } else {
            planes_symmetric(&mt)
        }
    }

    /// The stiffness matrix by quadrature (see [`ShaftElement::mass_quadrature`]).
    pub fn stiffness_quadrature(&self) -> Mat8 {
        planes_symmetric(&self.plane_quadrature(1.0).2)
    }

    /// The gyroscopic matrix by quadrature (see [`ShaftElement::mass_quadrature`]).
    pub fn gyroscopic_quadrature(&self) -> Mat8 {
        if !self.effects.gyroscopic {
            return Mat8::zeros();
        }
        planes_skew(&(self.plane_quadrature(1.0).1 * 2.0))
    }

    /// Geometric stiffness of one plane for the axial force P: P ∫ N'ᵀ N' dz with the
    /// Timoshenko shape functions of φ (the Euler–Bernoulli form when φ = 0).
    pub(crate) fn plane_geometric(&self) -> Mat4 {
        let l = self.length;
        let p = self.phi();
        let c = self.axial_force / (30.0 * l * (1.0 + p).powi(2));
        let k10 = 36.0 + 60.0 * p + 30.0 * p * p;
        let k11 = 3.0 * l;
        let k12 = (4.0 + 5.0 * p + 2.5 * p * p) * l * l;
        let k13 = (1.0 + 5.0 * p + 2.5 * p * p) * l * l;
        Mat4::from_row_slice(&[
            k10, k11, -k10, k11, //
            k11, k12, -k11, -k13, //
            -k10, -k11, k10, -k11, //
            k11, -k13, -k11, k12,
        ]) * c
    }

    /// Mass matrix [kg, kg·m, kg·m²]: translational plus (optional) rotary inertia.
    pub fn mass(&self) -> Mat8 {
        let mut m = self.plane_translational_mass();
        if self.effects.rotary_inertia {
            m += self.plane_rotary_mass();
        }
        planes_symmetric(&m)
    }

    /// Bending stiffness matrix [N/m, N, N·m] (without the geometric part).
    pub fn stiffness(&self) -> Mat8 {
        planes_symmetric(&self.plane_stiffness())
    }

    /// Geometric stiffness of the axial force [N/m].
    pub fn geometric_stiffness(&self) -> Mat8 {
        planes_symmetric(&self.plane_geometric())
    }

    /// Gyroscopic matrix G (multiplied by Ω in the equations): 2 M_R skew between the planes.
    pub fn gyroscopic(&self) -> Mat8 {
        if !self.effects.gyroscopic {
            return Mat8::zeros();
        }
        planes_skew(&(self.plane_rotary_mass() * 2.0))
    }

    /// Fixed-frame damping of the internal damping, η K [N·s/m].
    pub fn internal_damping_matrix(&self) -> Mat8 {
        self.stiffness() * self.internal_damping
    }

    /// Whether the element has proportional damping (α or β non-zero).
    pub fn has_proportional_damping(&self) -> bool {
        self.alpha != 0.0 || self.beta != 0.0
    }

    /// Stationary proportional damping of the lateral DOFs, α M + β (K + K_geo + K_T) [N·s/m]
    /// (K_T the torque stiffness, as ROSS 3.0.0's `alpha M() + beta K()`).
    pub fn proportional_damping_matrix(&self) -> Mat8 {
        self.mass() * self.alpha
            + (self.stiffness() + self.geometric_stiffness() + self.torque_stiffness()) * self.beta
    }

    /// Stiffness of the constant torque T [N·m] ([`ShaftElement::torque`]) over the lateral
    /// DOFs [N/m, N, N·m], non-symmetric, zero when T = 0:
    ///
    /// K_T = (T / L) (a bᵀ + b aᵀ + c dᵀ + d cᵀ) + (T / 2) (s_x dᵀ − s_y bᵀ),
    ///
    /// with the element-difference vectors a = e(x2) − e(x1), b = e(θx2) − e(θx1),
    /// c = e(y2) − e(y1), d = e(θy2) − e(θy1) and the sums s_x = e(θx1) + e(θx2),
    /// s_y = e(θy1) + e(θy2) (e(·) the unit vector of that element DOF). Its quadratic form is
    /// 2 T (Δx Δθx + Δy Δθy) / L + T (θ̄x Δθy − θ̄y Δθx) (Δ: right minus left, θ̄: mean); the
    /// last term is T ∫ (x′ y″ − y′ x″) dz with the section rotations (θy = x′, θx = −y′)
    /// interpolated linearly. The skew part, ±T/2 between θx and θy at each node, cancels at a
    /// node shared by two elements with the same T and remains at the ends of the torqued
    /// span, where the end moments make the load non-conservative. Both forms are invariant
    /// under a rotation of the section axes (a dot and a cross product of (x, y) and (θx, θy)),
    /// so K_T is the same in the fixed and the rotating frame: no speed-dependent term.
    ///
    /// This is ROSS 3.0.0's `Ktq` of `ShaftElement.K()` (`Ktq × torque / L`), mapped from
    /// ROSS's node order [x, y, z, α, β, θ] (α = θx, β = θy, the same signs) onto whirl's
    /// [x, y, θx, θy]; it does not depend on the section or on φ and couples no axial or
    /// torsional DOF. On a pinned–pinned span it gives the static critical torque of
    /// Greenhill (1883), T_cr = 2π E I / L (Timoshenko & Gere, *Theory of Elastic
    /// Stability*, 1961, §2.15), converging as O(h⁴) with the element size h (checked in
    /// tests/ross_torque.rs).
    pub fn torque_stiffness(&self) -> Mat8 {
        let mut k = Mat8::zeros();
        let t = self.torque;
        if t == 0.0 {
            return k;
        }
        // Element DOFs: [x1, y1, θx1, θy1, x2, y2, θx2, θy2].
        let diff = |i: usize| {
            let mut v = nalgebra::SVector::<f64, 8>::zeros();
            v[i] = -1.0;
            v[i + 4] = 1.0;
            v
        };
        let sum = |i: usize| {
            let mut v = nalgebra::SVector::<f64, 8>::zeros();
            v[i] = 1.0;
            v[i + 4] = 1.0;
            v
        };
        let (a, c, b, d) = (diff(0), diff(1), diff(2), diff(3));
        let (sx, sy) = (sum(2), sum(3));
        k += (a * b.transpose() + b * a.transpose() + c * d.transpose() + d * c.transpose())
            * (t / self.length);
        k += (sx * d.transpose() - sy * b.transpose()) * (t / 2.0);
        k
    }

    /// Circulatory stiffness per unit speed, η K_c (multiplied by Ω) [N·s/m].
    pub fn circulatory(&self) -> Mat8 {
        planes_skew(&(self.plane_stiffness() * self.internal_damping))
    }
}

/// 5-point Gauss–Legendre nodes on [−1, 1].
const GAUSS_T: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683,
    0.0,
    0.538_469_310_105_683,
    0.906_179_845_938_664,
];
/// 5-point Gauss–Legendre weights.
const GAUSS_W: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// Cowper's shear coefficient for a hollow circular section with Poisson's ratio ν and
/// diameter ratio m = d_i / d_o (Cowper 1966, Table 1).
pub fn cowper(nu: f64, m: f64) -> f64 {
    let a = (1.0 + m * m).powi(2);
    6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m * m)
}

/// Plane DOF `(w1, s1, w2, s2)` → element DOF and sign, for the x–z plane `(x, θy)`.
pub(crate) const XZ: [(usize, f64); 4] = [(0, 1.0), (3, 1.0), (4, 1.0), (7, 1.0)];
/// The same for the y–z plane `(y, −θx)`.
pub(crate) const YZ: [(usize, f64); 4] = [(1, 1.0), (2, -1.0), (5, 1.0), (6, -1.0)];

/// The same plane matrix in both planes (M, K, geometric stiffness).
fn planes_symmetric(p: &Mat4) -> Mat8 {
    let mut out = Mat8::zeros();
    for plane in [XZ, YZ] {
        for (a, &(i, si)) in plane.iter().enumerate() {
            for (b, &(j, sj)) in plane.iter().enumerate() {
                out[(i, j)] += si * sj * p[(a, b)];
            }
        }
    }
    out
}

/// `[0, P; −P, 0]` with rows of the x–z plane and columns of the y–z plane (gyroscopic and
/// circulatory matrices).
fn planes_skew(p: &Mat4) -> Mat8 {
    let mut out = Mat8::zeros();
    for (a, &(i, si)) in XZ.iter().enumerate() {
        for (b, &(j, sj)) in YZ.iter().enumerate() {
            out[(i, j)] += si * sj * p[(a, b)];
            out[(j, i)] -= si * sj * p[(a, b)];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    fn steel() -> Material {
        Material {
            density: 7810.0,
            youngs_modulus: 211e9,
            shear_modulus: 81.2e9,
        }
    }

    #[test]
    fn cowper_solid_and_thin_walled() {
        // Solid: κ = 6(1+ν)/(7+6ν); thin-walled tube (m → 1): κ = 2(1+ν)/(4+3ν) (Cowper 1966).
        let nu = 0.3;
        assert!((cowper(nu, 0.0) - 6.0 * 1.3 / (7.0 + 1.8)).abs() < 1e-15);
        assert!((cowper(nu, 1.0) - 2.0 * 1.3 / (4.0 + 0.9)).abs() < 1e-14);
    }

    #[test]
    fn rigid_body_translation_has_total_mass_and_no_stiffness() {
        let e = ShaftElement::new(0.3, 0.06, 0.02, steel());
        let mut u = SVector::<f64, 8>::zeros();
        u[0] = 1.0;
        u[4] = 1.0;
        let m = e.mass();
        assert!(((u.transpose() * m * u)[0] - e.mass_total()).abs() < 1e-12 * e.mass_total());
        assert!((e.stiffness() * u).norm() < 1e-6);
        // Rigid tilt about x: y = −θx·z ⇒ θx = 1 at both nodes, y2 = −L.
        let mut r = SVector::<f64, 8>::zeros();
        r[2] = 1.0;
        r[6] = 1.0;
        r[5] = -0.3;
        assert!(
            (e.stiffness() * r).norm() < 1e-3,
            "{}",
            (e.stiffness() * r).norm()
        );
        assert!((e.mass() - e.mass().transpose()).norm() < 1e-12);
        assert!((e.gyroscopic() + e.gyroscopic().transpose()).norm() < 1e-15);
    }

    #[test]
    fn bar_matrices_of_a_tapered_element_are_exact_integrals() {
        // A cone with equal ends collapses to the closed forms; a real cone's axial mass sums to
        // its frustum mass and its stiffness carries the mean area (1/L)∫A dz (closed form
        // `area()`), E Ā / L, the exact value for linear shape functions.
        let e = ShaftElement::new(0.3, 0.06, 0.02, steel());
        let a = e.area();
        let m = e.axial_mass();
        assert!((m[(0, 0)] - 7810.0 * a * 0.3 / 3.0).abs() < 1e-12 * m[(0, 0)]);
        assert!((m[(0, 1)] - 7810.0 * a * 0.3 / 6.0).abs() < 1e-12 * m[(0, 0)]);
        let t = ShaftElement::tapered(0.3, 0.06, 0.02, 0.09, 0.03, steel());
        let sum = t.axial_mass().sum();
        assert!((sum - t.mass_total()).abs() < 1e-12 * sum);
        let k = t.axial_stiffness()[(0, 0)];
        assert!((k - 211e9 * t.area() / 0.3).abs() < 1e-12 * k);
        // ∫ ρ J_p dz over the element: ρ·2·(mean I)·L.
        let jsum = t.torsional_mass().sum();
        let exact = 7810.0 * 2.0 * t.second_moment() * 0.3;
        assert!((jsum - exact).abs() < 1e-12 * exact);
    }

    #[test]
    fn geometric_stiffness_is_the_integral_of_the_timoshenko_slopes() {
        // P ∫ N'ᵀ N' dz with Nelson's Timoshenko deflection functions N(ξ; φ) (the `dn` of
        // `plane_quadrature`), by 5-point Gauss quadrature (exact: degree 4), equals the closed
        // form ROSS 3.0.0 uses, for a stubby element (φ ≈ 1.7) and a slender one; with shear
        // off (φ = 0) the closed form is the Euler–Bernoulli P/(30L)[36, 3L, 4L², −L²].
        for (l, od) in [(0.03, 0.1), (0.3, 0.05)] {
            let mut e = ShaftElement::new(l, od, 0.01, steel());
            e.axial_force = -1.7e5;
            let p = e.phi();
            let d = 1.0 + p;
            let mut want = Mat4::zeros();
            for (&t, &w) in GAUSS_T.iter().zip(&GAUSS_W) {
                let x = 0.5 * (1.0 + t);
                let dn = nalgebra::Vector4::new(
                    (-6.0 * x + 6.0 * x * x - p) / (d * l),
                    (1.0 - 4.0 * x + 3.0 * x * x + 0.5 * p * (1.0 - 2.0 * x)) / d,
                    (6.0 * x - 6.0 * x * x + p) / (d * l),
                    (-2.0 * x + 3.0 * x * x - 0.5 * p * (1.0 - 2.0 * x)) / d,
                );
                want += dn * dn.transpose() * (0.5 * w * l * e.axial_force);
            }
            let got = e.plane_geometric();
            assert!((got - want).norm() < 1e-13 * want.norm(), "φ = {p}");
            e.effects.shear = false;
            let eb = Mat4::from_row_slice(&[
                36.0,
                3.0 * l,
                -36.0,
                3.0 * l,
                3.0 * l,
                4.0 * l * l,
                -3.0 * l,
                -l * l,
                -36.0,
                -3.0 * l,
                36.0,
                -3.0 * l,
                3.0 * l,
                -l * l,
                -3.0 * l,
                4.0 * l * l,
            ]) * (e.axial_force / (30.0 * l));
            assert!((e.plane_geometric() - eb).norm() < 1e-14 * eb.norm());
        }
    }

    #[test]
    fn torque_stiffness_has_the_stated_quadratic_form_and_end_skew() {
        // qᵀ K_T q = 2T(Δx Δθx + Δy Δθy)/L + T(θ̄x Δθy − θ̄y Δθx) for random q; the skew part is
        // ±T/2 between θx and θy at each node, opposite at the two nodes (so it cancels where
        // two equal-torque elements meet); no entry without T.
        let mut e = ShaftElement::tapered(0.2, 0.06, 0.01, 0.05, 0.0, steel());
        assert_eq!(e.torque_stiffness(), Mat8::zeros());
        e.torque = 3e4;
        let (t, l) = (e.torque, e.length);
        let k = e.torque_stiffness();
        for seed in 0..5 {
            let q = SVector::<f64, 8>::from_fn(|i, _| ((i * 7 + seed * 3) as f64).sin());
            let (dx, dy, dtx, dty) = (q[4] - q[0], q[5] - q[1], q[6] - q[2], q[7] - q[3]);
            let (mtx, mty) = ((q[2] + q[6]) / 2.0, (q[3] + q[7]) / 2.0);
            let want = 2.0 * t * (dx * dtx + dy * dty) / l + t * (mtx * dty - mty * dtx);
            let got = (q.transpose() * k * q)[0];
            assert!((got - want).abs() < 1e-12 * t, "{got} vs {want}");
        }
        let skew = (k - k.transpose()) * 0.5;
        let mut want = Mat8::zeros();
        for (tx, ty, sign) in [(2, 3, -1.0), (6, 7, 1.0)] {
            want[(tx, ty)] = sign * t / 2.0;
            want[(ty, tx)] = -sign * t / 2.0;
        }
        assert!((skew - want).norm() < 1e-12 * t);
        // β K_e includes the torque term (ROSS's `beta K()`).
        e.beta = 1e-5;
        let c = e.proportional_damping_matrix();
        let no_torque = ShaftElement {
            torque: 0.0,
            ..e.clone()
        };
        assert!((c - no_torque.proportional_damping_matrix() - k * 1e-5).norm() < 1e-12);
    }

    #[test]
    fn proportional_damping_is_alpha_m_plus_beta_k() {
        let mut e = ShaftElement::tapered(0.2, 0.06, 0.01, 0.05, 0.0, steel());
        e.axial_force = 3e4;
        assert!(!e.has_proportional_damping());
        assert_eq!(e.proportional_damping_matrix(), Mat8::zeros());
        e.alpha = 2.0;
        e.beta = 1e-5;
        let want = e.mass() * 2.0 + (e.stiffness() + e.geometric_stiffness()) * 1e-5;
        assert!((e.proportional_damping_matrix() - want).norm() <= 1e-15 * want.norm());
        // Stationary: no circulatory term from α, β.
        assert_eq!(e.circulatory(), Mat8::zeros());
    }
}
