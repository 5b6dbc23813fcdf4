// armctl/model.hpp — the 2-link planar rigid arm of sec. 2.1 (eq. 1) with Table 1's parameters.
//
//   M(q) q̈ + C(q, q̇) q̇ + G(q) = τ − f                                         (1)
//
// Angles are measured from the horizontal (G ∝ cos q1). The centre-of-mass distances are not
// given by the paper; following the textbook the parameter set comes from (Ge, Lee & Harris
// 1998) lc_i = l_i / 2, and I_i are the inertias about each link's centre of mass.
//
// Departure from the print: the paper's G1 reads (m1 lc2 + m2 l1) g cos q1 + ...; the
// Lagrangian of the arm gives (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1+q2), used here.
#pragma once

#include <algorithm>
#include <limits>
#include <type_traits>

#include "armctl/fast_math.hpp"
#include "armctl/fields.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// Physical parameters of the arm (constant, like Pinocchio's Model). Units: kg, m, kg m², m/s².
struct ArmParams {
  /// The joint count n: ArmParams is a model of the interface of docs/DESIGN.md ("n joints and
  /// other models").
  static constexpr int kDof = 2;
  double m1 = 2.0;        ///< mass of link 1 (Table 1)
  double m2 = 0.85;       ///< mass of link 2 (Table 1)
  double l1 = 0.35;       ///< length of link 1 (Table 1)
  double l2 = 0.31;       ///< length of link 2 (Table 1; enters only through lc2)
  double lc1 = 0.35 / 2;  ///< joint 1 to centre of mass of link 1 (l1/2, DESIGN.md defaults)
  double lc2 = 0.31 / 2;  ///< joint 2 to centre of mass of link 2 (l2/2, DESIGN.md defaults)
  double I1 = 61.25e-3;   ///< inertia of link 1 about its centre of mass (Table 1)
  double I2 = 20.42e-3;   ///< inertia of link 2 about its centre of mass (Table 1)
  double g = 9.8;         ///< gravitational acceleration (Table 1)

  /// The field list (fields.hpp): masses, lengths, inertias finite and > 0; lc_i and g may be
  /// zero (g = 0: an arm moving in a horizontal plane).
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<ArmParams>(v);
    f("m1", &ArmParams::m1, fields::positive(), "kg", "mass of link 1", "Table 1");
    f("m2", &ArmParams::m2, fields::positive(), "kg", "mass of link 2", "Table 1");
    f("l1", &ArmParams::l1, fields::positive(), "m", "length of link 1", "Table 1");
    f("l2", &ArmParams::l2, fields::positive(), "m", "length of link 2", "Table 1");
    f("lc1", &ArmParams::lc1, fields::non_negative(), "m",
      "joint 1 to the centre of mass of link 1 (l1/2; not in the paper)", "");
    f("lc2", &ArmParams::lc2, fields::non_negative(), "m",
      "joint 2 to the centre of mass of link 2 (l2/2; not in the paper)", "");
    f("I1", &ArmParams::I1, fields::positive(), "kg m^2",
      "inertia of link 1 about its centre of mass", "Table 1");
    f("I2", &ArmParams::I2, fields::positive(), "kg m^2",
      "inertia of link 2 about its centre of mass", "Table 1");
    f("g", &ArmParams::g, fields::non_negative(), "m/s^2", "gravitational acceleration", "Table 1");
  }
};

/// The model the controllers may use (sec. 4, "only 60 % of C, G, M known"): the arm with
/// m1, m2, I1, I2 scaled by `fraction`. M, C and G are linear in these four, so this is
/// exactly M̄ = fraction·M, C̄ = fraction·C, Ḡ = fraction·G.
inline ArmParams nominal(const ArmParams& p, double fraction) noexcept {
  ArmParams n = p;
  n.m1 *= fraction;
  n.m2 *= fraction;
  n.I1 *= fraction;
  n.I2 *= fraction;
  return n;
}

/// The trigonometric functions of q that M, C and G share: computed once per step.
struct ArmTrig {
  double c1, c12, s2, c2;
};

/// cos q1, cos(q1+q2), sin q2, cos q2 for the joint angles q (2): the three arguments go
/// through one vectorised sin/cos evaluation (fast_math.hpp, within ~2 ulp of libm).
/// cos(q1+q2) is evaluated directly, not as c1 c2 − s1 s2, so G2 keeps full relative
/// accuracy where it is small.
inline ArmTrig arm_trig(const Vec2& q) noexcept {
  const double x[3] = {q(0), q(0) + q(1), q(1)};
  double s[4], c[4];  // four lanes (the last one unused): no copy out of a padded block
  detail::sincos_pad4<3>(x, s, c);
  return ArmTrig{c[0], c[1], s[2], c[2]};
}

/// Inertia matrix M(q) (sec. 2.1) from precomputed trig terms.
inline Mat2 inertia(const ArmParams& p, const ArmTrig& tr) noexcept {
  const double a = p.m2 * p.l1 * p.lc2;
  const double m22 = p.m2 * p.lc2 * p.lc2 + p.I2;
  const double m12 = m22 + a * tr.c2;
  const double m11 = p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2) + p.I1 + p.I2 +
                     2.0 * a * tr.c2;
  Mat2 M;
  M << m11, m12, m12, m22;
  return M;
}

/// Centripetal and Coriolis matrix C(q, q̇) (sec. 2.1); with it Ṁ − 2C is skew (Lemma 2).
inline Mat2 coriolis(const ArmParams& p, const ArmTrig& tr, const Vec2& qd) noexcept {
  const double h = p.m2 * p.l1 * p.lc2 * tr.s2;
  Mat2 C;
  C << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
  return C;
}

/// Gravity vector G(q) (sec. 2.1, G1 corrected: m1 lc1, not m1 lc2).
inline Vec2 gravity(const ArmParams& p, const ArmTrig& tr) noexcept {
  const double g2 = p.m2 * p.lc2 * p.g * tr.c12;
  return Vec2((p.m1 * p.lc1 + p.m2 * p.l1) * p.g * tr.c1 + g2, g2);
}

/// M(q) for the joint angles q (2): 2×2, symmetric positive definite.
inline Mat2 inertia(const ArmParams& p, const Vec2& q) noexcept { return inertia(p, arm_trig(q)); }
/// C(q, q̇) for joint angles q (2) and velocities q̇ (2): 2×2.
inline Mat2 coriolis(const ArmParams& p, const Vec2& q, const Vec2& qd) noexcept {
  return coriolis(p, arm_trig(q), qd);
}
/// G(q) for joint angles q (2): 2.
inline Vec2 gravity(const ArmParams& p, const Vec2& q) noexcept { return gravity(p, arm_trig(q)); }

/// Potential energy P(q), with G = ∂P/∂q.
inline double potential_energy(const ArmParams& p, const Vec2& q) noexcept {
  return (p.m1 * p.lc1 + p.m2 * p.l1) * p.g * std::sin(q(0)) +
         p.m2 * p.lc2 * p.g * std::sin(q(0) + q(1));
}

/// Kinetic energy ½ q̇ᵀ M(q) q̇.
inline double kinetic_energy(const ArmParams& p, const Vec2& q, const Vec2& qd) noexcept {
  return 0.5 * qd.dot(inertia(p, q) * qd);
}

/// Solves the 2×2 SPD system M x = b in closed form (M symmetric by construction).
inline Vec2 solve2(const Mat2& M, const Vec2& b) noexcept {
  const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  return Vec2((M(1, 1) * b(0) - M(0, 1) * b(1)) / det, (M(0, 0) * b(1) - M(1, 0) * b(0)) / det);
}

/// The products of the arm's parameters that M, C and G of (1) are made of, formed once (a
/// closed loop forms them once per run, see prepare_dynamics) instead of in every RK4 stage.
/// Each is formed with the same operations in the same order as in inertia(), coriolis() and
/// gravity(), so forward_dynamics() from them gives the same bits.
struct ArmConstants {
  static constexpr int kDof = 2;
  double a;    ///< m2 l1 lc2: M12 = m22 + a cos q2, M11 = m11c + 2a cos q2, C's h = a sin q2
  double m22;  ///< M22 = m2 lc2² + I2
  double m11c; ///< m1 lc1² + m2 (l1² + lc2²) + I1 + I2 (M11 without its cos q2 term)
  double g1;   ///< (m1 lc1 + m2 l1) g: G1 = g1 cos q1 + G2
  double g2;   ///< m2 lc2 g: G2 = g2 cos(q1 + q2)
};

/// The constants of ArmParams `p` (kg m², N m).
inline ArmConstants arm_constants(const ArmParams& p) noexcept {
  return ArmConstants{p.m2 * p.l1 * p.lc2, p.m2 * p.lc2 * p.lc2 + p.I2,
                      p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2) + p.I1 + p.I2,
                      (p.m1 * p.lc1 + p.m2 * p.l1) * p.g, p.m2 * p.lc2 * p.g};
}

/// Forward dynamics (1) from the arm's constants: q̈ = M⁻¹(τ − f − C q̇ − G), written out
/// without temporaries: M, C q̇ and G as in inertia(), coriolis() · q̇ and gravity() (the same
/// operations in the same order, so the same bits), then solve2's closed form. Arguments:
/// q, q̇ (2), τ (2), f (2).
inline Vec2 forward_dynamics(const ArmConstants& k, const Vec2& q, const Vec2& qd,
                             const Vec2& tau, const Vec2& f) noexcept {
  const ArmTrig tr = arm_trig(q);
  const double m12 = k.m22 + k.a * tr.c2;
  const double m11 = k.m11c + 2.0 * k.a * tr.c2;
  const double h = k.a * tr.s2;
  // C q̇ row by row as the 2×2 product sums it (C22 = 0 kept: 0·q̇2 is what the product adds)
  const double cqd0 = -h * qd(1) * qd(0) + -h * (qd(0) + qd(1)) * qd(1);
  const double cqd1 = h * qd(0) * qd(0) + 0.0 * qd(1);
  const double g2 = k.g2 * tr.c12;
  const double b0 = tau(0) - f(0) - cqd0 - (k.g1 * tr.c1 + g2);
  const double b1 = tau(1) - f(1) - cqd1 - g2;
  const double det = m11 * k.m22 - m12 * m12;
  return Vec2((k.m22 * b0 - m12 * b1) / det, (m11 * b1 - m12 * b0) / det);
}

/// Forward dynamics (1): q̈ = M⁻¹(τ − f − C q̇ − G). Arguments: q, q̇ (2), τ (2), f (2).
inline Vec2 forward_dynamics(const ArmParams& p, const Vec2& q, const Vec2& qd, const Vec2& tau,
                             const Vec2& f) noexcept {
  return forward_dynamics(arm_constants(p), q, qd, tau, f);
}

/// What a closed loop integrates: for the paper's arm its constants (formed once per run, so
/// the RK4 stages do not re-form them); any other model as it is (a reference to it).
template <class Plant>
inline const Plant& prepare_dynamics(const Plant& p) noexcept {
  return p;
}
/// The paper's arm: arm_constants(p).
inline ArmConstants prepare_dynamics(const ArmParams& p) noexcept { return arm_constants(p); }

/// Other headers may test this to know DynamicsTerms is defined here.
#define ARMCTL_HAS_DYNAMICS_TERMS 1
/// M(q), C(q, q̇) and G(q) of (1) at one state, computed together (the model interface of
/// docs/DESIGN.md): M, C are NJ×NJ, G is NJ.
template <int NJ>
struct DynamicsTerms {
  Mat<NJ> M;
  Mat<NJ> C;
  Vec<NJ> G;
};

/// M(q), C(q, q̇), G(q) of the arm from the trigonometric terms `tr` of q (arm_trig) and q̇ (2):
/// dynamics_terms(p, q, qd) with arm_trig(q) formed ahead (bit for bit).
ARMCTL_ALWAYS_INLINE DynamicsTerms<2> dynamics_terms(const ArmParams& p, const ArmTrig& tr,
                                                     const Vec2& qd) noexcept {
  return DynamicsTerms<2>{inertia(p, tr), coriolis(p, tr, qd), gravity(p, tr)};
}

/// M(q), C(q, q̇), G(q) of the arm for q, q̇ (2) with the trigonometric terms computed once:
/// the same expressions as inertia(), coriolis(), gravity() (bit for bit). Always inlined: a
/// controller's step reads M, C, G straight from registers instead of a returned copy.
ARMCTL_ALWAYS_INLINE DynamicsTerms<2> dynamics_terms(const ArmParams& p, const Vec2& q,
                                                     const Vec2& qd) noexcept {
  return dynamics_terms(p, arm_trig(q), qd);
}

/// What the nominal model's dynamics_terms needs of q alone, formed ahead of the rest of a step
/// (a controller forms it before its vector algebra, so that nothing else is live across the
/// sin/cos kernel's call): for the paper's arm arm_trig(q), then dynamics_terms(p, tr, q̇); for
/// any other model q itself, then its dynamics_terms(model, q, q̇). Either way the same bits.
template <class Model>
inline const Vec<dof_v<Model>>& configuration_terms(const Model&,
                                                    const Vec<dof_v<Model>>& q) noexcept {
  return q;
}
/// The paper's arm: cos q1, cos(q1+q2), sin q2, cos q2 (arm_trig).
inline ArmTrig configuration_terms(const ArmParams&, const Vec2& q) noexcept { return arm_trig(q); }

/// The default known (nominal) model of a controller's params: for the paper's arm the arm
/// with 60 % of its masses and inertias (sec. 4); another model type must be given to the
/// params' constructor (or be default-constructible).
template <class Model>
inline Model default_nominal() {
  if constexpr (std::is_same_v<Model, ArmParams>) {
    return nominal(ArmParams{}, 0.6);
  } else {
    return Model{};
  }
}

/// The first invalid top-level field of a model with a field list (ArmParams), or nullptr; a
/// model without one (a model from a URDF) is validated when it is constructed.
template <class Model>
inline const char* invalid_model(const Model& m) noexcept {
  if constexpr (fields::has_fields<Model>::value) {
    return invalid_field(m);
  } else {
    return nullptr;
  }
}

/// The smallest eigenvalue of M(q) over all configurations (kg m²). M depends on q2 only, and
/// affinely on cos q2, so λmin (a concave function of the matrix) is smallest at cos q2 = ±1.
inline double min_inertia_eigenvalue(const ArmParams& arm) noexcept {
  double lo = std::numeric_limits<double>::infinity();
  for (double q2 : {0.0, 3.141592653589793}) {
    const Mat2 M = inertia(arm, Vec2(0.0, q2));
    const double tr = M(0, 0) + M(1, 1), det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    const double lmin = 0.5 * (tr - std::sqrt(std::max(tr * tr - 4.0 * det, 0.0)));
    lo = std::min(lo, lmin);
  }
  return lo;
}

}  // namespace armctl
