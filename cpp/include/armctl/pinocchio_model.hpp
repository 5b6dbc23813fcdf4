// armctl/pinocchio_model.hpp — a rigid-body model of NJ joints computed by Pinocchio, with the
// same free functions as the paper's closed-form ArmParams (model.hpp), so that the controllers
// and the simulator take either.
//
//   M(q) q̈ + C(q, q̇) q̇ + G(q) = τ − f                                         (1)
//
// for any serial arm read from a URDF (loader: pinocchio_urdf.hpp): M by the composite rigid
// body algorithm (crba, symmetrised) plus the armature on its diagonal, C by Pinocchio's
// computeCoriolisMatrix (the Christoffel form, so Ṁ − 2C is skew: Lemma 2 holds as for the
// 2-link arm), G by computeGeneralizedGravity, q̈ by the articulated-body algorithm (aba, which
// includes the same armature). Every argument and result is a fixed-size Eigen vector or
// matrix of NJ (rows) — NJ the joint count, fixed at compile time.
//
// Like a controller, one model belongs to one thread: it owns a pinocchio::Data workspace
// (`mutable`, allocated at construction), which every evaluation overwrites. After
// construction no evaluation allocates or throws: the vectors are passed to Pinocchio as
// Eigen::Ref<const VectorXd> views (no copy), which also selects the algorithms Pinocchio
// ships compiled (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), keeping compile times short.
// Construction and set_armature() validate and may throw std::invalid_argument (configure
// time, never on the real-time path).
#pragma once

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "armctl/model.hpp"
#include "armctl/types.hpp"

namespace armctl {

#ifndef ARMCTL_HAS_DYNAMICS_TERMS
#define ARMCTL_HAS_DYNAMICS_TERMS 1
/// M, C and G of one state at once (interface of every model; model.hpp owns the definition
/// once it defines ARMCTL_HAS_DYNAMICS_TERMS). M, C: NJ×NJ; G: NJ.
template <int NJ>
struct DynamicsTerms {
  Eigen::Matrix<double, NJ, NJ> M, C;
  Eigen::Matrix<double, NJ, 1> G;
};
#endif

/// A Pinocchio model of NJ one-degree-of-freedom joints (revolute or prismatic: nq = nv = NJ).
template <int NJ>
class PinocchioModel {
 public:
  static_assert(NJ >= 1, "PinocchioModel needs at least one joint");
  static constexpr int kDof = NJ;
  using VecN = Eigen::Matrix<double, NJ, 1>;
  using MatN = Eigen::Matrix<double, NJ, NJ>;

  /// Number of configurations sampled for min_inertia_eigenvalue() by default.
  static constexpr int kDefaultEigenSamples = 512;

  /// Wraps an already built (and reduced) pinocchio::Model.
  /// `model`: nq = nv = NJ, every joint with one coordinate (else std::invalid_argument naming
  /// `source` and the joints); `armature` (NJ, kg m² or kg, ≥ 0, finite): rotor inertia added
  /// to M's diagonal and to ABA; `source`: what the model came from (file name or "URDF
  /// string"), used in every error message; `eigen_samples`: configurations sampled within the
  /// joint limits for min_inertia_eigenvalue() (≥ 1; the mid configuration is always one).
  explicit PinocchioModel(pinocchio::Model model, const VecN& armature = VecN::Zero(),
                          std::string source = "pinocchio::Model",
                          int eigen_samples = kDefaultEigenSamples)
      : model_(std::move(model)),
        data_(model_),
        source_(std::move(source)),
        eigen_samples_(eigen_samples) {
    check_structure();
    for (pinocchio::JointIndex j = 1; j < model_.njoints; ++j) names_.push_back(model_.names[j]);
    // each joint's motion subspace S_i in its own frame (constant for a fixed-axis joint): the
    // velocity of body i when only joint i moves, at unit speed
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(NJ);
    for (pinocchio::JointIndex j = 1; j < model_.njoints; ++j) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(NJ);
      e(model_.joints[j].idx_v()) = 1.0;
      pinocchio::forwardKinematics(model_, data_, q0, e);
      axes_.push_back(data_.v[j]);
    }
    set_armature(armature);
  }

  /// Joint names in the order of q (NJ).
  const std::vector<std::string>& joint_names() const noexcept { return names_; }
  /// Where the model came from (file name, "URDF string" or "pinocchio::Model").
  const std::string& source() const noexcept { return source_; }
  /// The wrapped Pinocchio model (armature and gravity included).
  const pinocchio::Model& pinocchio_model() const noexcept { return model_; }

  /// Armature per joint (NJ), added to the diagonal of M and used by ABA.
  VecN armature() const { return model_.armature; }
  /// Sets the armature (NJ, finite and ≥ 0, else std::invalid_argument naming the joint) and
  /// recomputes min_inertia_eigenvalue(). Configure time only (not real-time safe).
  void set_armature(const VecN& armature) {
    for (int i = 0; i < NJ; ++i) {
      if (!std::isfinite(armature(i)) || armature(i) < 0.0) {
        throw std::invalid_argument(source_ + ": armature of joint '" + names_[i] +
                                    "' must be finite and >= 0, got " +
                                    std::to_string(armature(i)));
      }
    }
    model_.armature = armature;
    VecN q_worst;
    lambda_min_ = sample_min_eigenvalue(q_worst);
    if (!(lambda_min_ > 0.0)) {
      // name the joint that moves most along the eigenvector of the smallest eigenvalue
      Eigen::SelfAdjointEigenSolver<MatN> eig(inertia(q_worst));
      Eigen::Index j = 0;
      eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&j);
      throw std::invalid_argument(source_ + ": the inertia matrix M(q) is not positive definite "
                                  "(smallest eigenvalue " + std::to_string(lambda_min_) +
                                  " kg m^2, mostly joint '" + names_[j] +
                                  "'): a joint moves no inertia; check the link inertias or "
                                  "add armature");
    }
  }

  /// The controller's nominal model for this robot: the same kinematics with every link's mass
  /// and rotational inertia (about its centre of mass), and the armature, multiplied by
  /// `fraction` (finite, > 0). M, C and G are linear in these, so M̄ = fraction·M,
  /// C̄ = fraction·C and Ḡ = fraction·G (to rounding): sec. 4's "only 60 % of M, C, G known"
  /// for any robot. Configure time (allocates; std::invalid_argument on a bad fraction).
  PinocchioModel scaled(double fraction) const {
    if (!(std::isfinite(fraction) && fraction > 0.0)) {
      throw std::invalid_argument(source_ + ": scaled: fraction must be finite and > 0, got " +
                                  std::to_string(fraction));
    }
    pinocchio::Model m = model_;
    for (auto& body : m.inertias) {
      pinocchio::Symmetric3 rot = body.inertia();
      rot.data() *= fraction;
      body = pinocchio::Inertia(fraction * body.mass(), body.lever(), rot);
    }
    const VecN armature = fraction * model_.armature;
    return PinocchioModel(std::move(m), armature, source_, eigen_samples_);
  }

  /// Gravitational acceleration in the world frame (3, m/s²; URDF default (0, 0, −9.81)).
  Eigen::Vector3d gravity_vector() const { return model_.gravity.linear(); }
  /// Sets the gravitational acceleration (3, finite). Configure time only.
  void set_gravity_vector(const Eigen::Vector3d& g) {
    if (!all_finite(g)) throw std::invalid_argument(source_ + ": gravity must be finite");
    model_.gravity.linear(g);
  }

  /// Joint position limits (NJ; rad or m) from the URDF.
  VecN lower_position_limit() const { return model_.lowerPositionLimit; }
  VecN upper_position_limit() const { return model_.upperPositionLimit; }
  /// Joint velocity limits (NJ; rad/s or m/s) from the URDF.
  VecN velocity_limit() const { return model_.upperVelocityLimit; }
  /// Joint torque (force) limits (NJ; N m or N) from the URDF's effort limits.
  VecN effort_limit() const { return model_.upperEffortLimit; }
  /// The middle of the position limits (NJ); 0 for a joint without finite limits.
  VecN q_mid() const {
    VecN q;
    for (int i = 0; i < NJ; ++i) {
      const double lo = model_.lowerPositionLimit(i), hi = model_.upperPositionLimit(i);
      q(i) = (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (lo + hi) : 0.0;
    }
    return q;
  }

  /// λmin of M(q) (armature included) over the sampled configurations: a configure-time
  /// estimate of the smallest eigenvalue over the joint range, used by the FV one-period gain
  /// bound. Sampling can only overestimate the true minimum over the range.
  double lambda_min() const noexcept { return lambda_min_; }

  // --- evaluations (real-time: no allocation, no exception) -------------------------------
  /// M(q), symmetric (crba's upper triangle mirrored), armature on the diagonal.
  MatN inertia(const VecN& q) const noexcept {
    pinocchio::crba(model_, data_, Ref(q));
    return data_.M.template selfadjointView<Eigen::Upper>();
  }
  /// C(q, q̇): Pinocchio's Coriolis matrix, Ṁ − 2C skew (Lemma 2).
  MatN coriolis(const VecN& q, const VecN& qd) const noexcept {
    return pinocchio::computeCoriolisMatrix(model_, data_, Ref(q), Ref(qd));
  }
  /// G(q) (NJ).
  VecN gravity(const VecN& q) const noexcept {
    return pinocchio::computeGeneralizedGravity(model_, data_, Ref(q));
  }
  /// C(q, q̇) q̇ + G(q) (NJ) by one recursive Newton–Euler pass at zero acceleration.
  VecN bias(const VecN& q, const VecN& qd) const noexcept {
    const VecN zero = VecN::Zero();
    return pinocchio::rnea(model_, data_, Ref(q), Ref(qd), Ref(zero));
  }
  /// M(q) a + C(q, q̇) w + G(q) (NJ) in one Newton–Euler pass (the passivity-based form of
  /// Niemeyer & Slotine): RNEA with every velocity product symmetrised in (q̇, w). C(q, q̇) w of
  /// the Christoffel form is symmetric in q̇ and w, so it is the polar form of C(q, v) v, which
  /// RNEA computes; a, w: any two joint vectors (NJ), e.g. q̈_r and q̇_r of a passivity-based
  /// law (FV (19): a = −L, w = q̇ − s; backstepping (9): a = 0, w = α). Uses the workspace's
  /// v, ov, a_gf and f as scratch.
  VecN mcw_g(const VecN& q, const VecN& qd, const VecN& a, const VecN& w) const noexcept {
    return pass<false>(q, qd, a, w, nullptr, nullptr);
  }
  /// The same M a + C w + G (NJ), and in the same pass what the momentum observer
  /// (disturbance_observer.hpp) needs of the model: the generalized momentum
  /// `momentum` = M(q) q̇ and `drift` = C(q, q̇)ᵀ q̇ − G(q) (NJ each), so that ṗ = τ + drift − d
  /// (Lemma 2: Ṁ = C + Cᵀ). Per body i, with H_i the spatial momentum of the subtree of body i
  /// and S_i its joint axis (frame i): p_i = S_i·H_i + armature_i q̇_i and, since
  /// d/dt S_i = v_i × S_i and d/dt H_i = joint wrench + gravity on the subtree,
  /// (Cᵀ q̇)_i = (v_i × S_i)·H_i and G_i = S_i·(gravity's RNEA force of the subtree).
  /// Uses v, ov, a_gf, f, h and of of the workspace as scratch.
  VecN mcw_g_momentum(const VecN& q, const VecN& qd, const VecN& a, const VecN& w,
                      VecN& momentum, VecN& drift) const noexcept {
    return pass<true>(q, qd, a, w, &momentum, &drift);
  }
  /// (1): q̈ = M⁻¹(τ − f − C q̇ − G) by the articulated-body algorithm (armature included).
  VecN forward_dynamics(const VecN& q, const VecN& qd, const VecN& tau,
                        const VecN& f) const noexcept {
    const VecN u = tau - f;
    return pinocchio::aba(model_, data_, Ref(q), Ref(qd), Ref(u));
  }

 private:
  using Ref = Eigen::Ref<const Eigen::VectorXd>;

  // The one pass of mcw_g: forward over the bodies (velocities with q̇ and with w, the
  // acceleration with a and the symmetrised velocity products, the body forces), backward
  // (joint torques, forces carried to the parent). With kMomentum also the subtree momenta
  // H_i = Σ I_j v_j and the gravity-only forces for `momentum` and `drift` (see mcw_g).
  template <bool kMomentum>
  VecN pass(const VecN& q, const VecN& qd, const VecN& a, const VecN& w, VecN* momentum,
            VecN* drift) const noexcept {
    pinocchio::forwardKinematics(model_, data_, Ref(q));  // data_.liMi: joint placements at q
    auto& v = data_.v;
    auto& vw = data_.ov;
    auto& acc = data_.a_gf;
    auto& f = data_.f;
    auto& h = data_.h;    // kMomentum: I_i v_i, then the subtree momentum H_i
    auto& fg = data_.of;  // kMomentum: gravity's force on body i, then summed over the subtree
    v[0].setZero();
    vw[0].setZero();
    acc[0] = -model_.gravity;
    // kMomentum: −g in frame i (a pure linear acceleration: carried by the rotation alone)
    Eigen::Vector3d ag[NJ + 1];
    if constexpr (kMomentum) ag[0] = -model_.gravity.linear();
    const auto nj = static_cast<pinocchio::JointIndex>(model_.njoints);
    for (pinocchio::JointIndex i = 1; i < nj; ++i) {
      const pinocchio::JointIndex p = model_.parents[i];
      const int k = model_.joints[i].idx_v();
      const pinocchio::SE3& X = data_.liMi[i];
      const pinocchio::Motion& S = axes_[i - 1];
      v[i] = X.actInv(v[p]) + S * qd(k);
      vw[i] = X.actInv(vw[p]) + S * w(k);
      acc[i] = X.actInv(acc[p]) + S * a(k) + (v[i].cross(S * w(k)) + vw[i].cross(S * qd(k))) * 0.5;
      const pinocchio::Inertia& I = model_.inertias[i];
      const pinocchio::Force Iv = I * v[i];
      f[i] = I * acc[i] + (v[i].cross(I * vw[i]) + vw[i].cross(Iv)) * 0.5;
      if constexpr (kMomentum) {
        // I_i (0, ag) = (m ag, c × m ag): the RNEA force of gravity alone (G = S·Σ of these)
        ag[i].noalias() = X.rotation().transpose() * ag[p];
        const Eigen::Vector3d mg = I.mass() * ag[i];
        h[i] = Iv;
        fg[i].linear(mg);
        fg[i].angular(I.lever().cross(mg));
      }
    }
    VecN tau;
    for (pinocchio::JointIndex i = nj - 1; i >= 1; --i) {
      const int k = model_.joints[i].idx_v();
      const pinocchio::Motion& S = axes_[i - 1];
      tau(k) = S.dot(f[i]) + model_.armature(k) * a(k);
      const pinocchio::JointIndex p = model_.parents[i];
      if constexpr (kMomentum) {
        (*momentum)(k) = S.dot(h[i]) + model_.armature(k) * qd(k);
        (*drift)(k) = v[i].cross(S).dot(h[i]) - S.dot(fg[i]);
        if (p > 0) h[p] += data_.liMi[i].act(h[i]), fg[p] += data_.liMi[i].act(fg[i]);
      }
      if (p > 0) f[p] += data_.liMi[i].act(f[i]);
    }
    return tau;
  }

  void check_structure() const {
    std::string joints;
    bool one_dof = true;
    for (pinocchio::JointIndex j = 1; j < model_.njoints; ++j) {
      const auto& jm = model_.joints[j];
      joints += (joints.empty() ? "" : ", ") + model_.names[j] + " (" + jm.shortname() + ")";
      if (jm.nq() != 1 || jm.nv() != 1) one_dof = false;
    }
    if (model_.nq != NJ || model_.nv != NJ || !one_dof) {
      throw std::invalid_argument(
          source_ + ": expected " + std::to_string(NJ) +
          " one-coordinate joints (revolute or prismatic), got nq = " + std::to_string(model_.nq) +
          ", nv = " + std::to_string(model_.nv) + " from joints [" + joints +
          "]; lock the extra joints (locked_joints) or choose the joints to keep");
    }
    if (eigen_samples_ < 1) throw std::invalid_argument(source_ + ": eigen_samples must be >= 1");
  }

  // Smallest eigenvalue of M over q_mid and eigen_samples − 1 configurations drawn uniformly
  // within the position limits ([−π, π] for a joint without finite limits) by a fixed
  // generator (the result is reproducible).
  double sample_min_eigenvalue(VecN& q_worst) const {
    constexpr double kPi = 3.14159265358979323846;
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    auto uniform = [&state]() {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
    };
    double lmin = INFINITY;
    VecN q = q_mid();
    q_worst = q;
    for (int s = 0; s < eigen_samples_; ++s) {
      if (s > 0) {
        for (int i = 0; i < NJ; ++i) {
          double lo = model_.lowerPositionLimit(i), hi = model_.upperPositionLimit(i);
          if (!std::isfinite(lo) || !std::isfinite(hi)) lo = -kPi, hi = kPi;
          q(i) = lo + (hi - lo) * uniform();
        }
      }
      Eigen::SelfAdjointEigenSolver<MatN> eig(inertia(q), Eigen::EigenvaluesOnly);
      if (!(eig.eigenvalues()(0) >= lmin)) lmin = eig.eigenvalues()(0), q_worst = q;
    }
    return lmin;
  }

  pinocchio::Model model_;
  mutable pinocchio::Data data_;
  std::string source_;
  std::vector<std::string> names_;
  std::vector<pinocchio::Motion> axes_;  // S_i of each joint, in its own frame
  int eigen_samples_;
  double lambda_min_ = 0.0;
};

// --- the model interface (interface.md), found by ADL --------------------------------------

/// M(q) (NJ×NJ, SPD). q: joint positions (NJ).
template <int NJ>
inline Eigen::Matrix<double, NJ, NJ> inertia(const PinocchioModel<NJ>& m,
                                            const typename PinocchioModel<NJ>::VecN& q) noexcept {
  return m.inertia(q);
}
/// C(q, q̇) (NJ×NJ), Christoffel form. q, qd: positions and velocities (NJ).
template <int NJ>
inline Eigen::Matrix<double, NJ, NJ> coriolis(const PinocchioModel<NJ>& m,
                                             const typename PinocchioModel<NJ>::VecN& q,
                                             const typename PinocchioModel<NJ>::VecN& qd) noexcept {
  return m.coriolis(q, qd);
}
/// G(q) (NJ).
template <int NJ>
inline Eigen::Matrix<double, NJ, 1> gravity(const PinocchioModel<NJ>& m,
                                           const typename PinocchioModel<NJ>::VecN& q) noexcept {
  return m.gravity(q);
}
/// (1): q̈ = M⁻¹(τ − f − C q̇ − G) (NJ). tau: joint torques, f: disturbance torques (NJ).
template <int NJ>
inline Eigen::Matrix<double, NJ, 1> forward_dynamics(
    const PinocchioModel<NJ>& m, const typename PinocchioModel<NJ>::VecN& q,
    const typename PinocchioModel<NJ>::VecN& qd, const typename PinocchioModel<NJ>::VecN& tau,
    const typename PinocchioModel<NJ>::VecN& f) noexcept {
  return m.forward_dynamics(q, qd, tau, f);
}
/// M, C and G of one state (crba + computeCoriolisMatrix + computeGeneralizedGravity).
template <int NJ>
inline DynamicsTerms<NJ> dynamics_terms(const PinocchioModel<NJ>& m,
                                        const typename PinocchioModel<NJ>::VecN& q,
                                        const typename PinocchioModel<NJ>::VecN& qd) noexcept {
  DynamicsTerms<NJ> t;
  t.M = m.inertia(q);
  t.C = m.coriolis(q, qd);
  t.G = m.gravity(q);
  return t;
}
/// M(q) a + C(q, q̇) w + G(q) (NJ) in one passivity-based Newton–Euler pass (see the member).
template <int NJ>
inline Eigen::Matrix<double, NJ, 1> mcw_g(const PinocchioModel<NJ>& m,
                                         const typename PinocchioModel<NJ>::VecN& q,
                                         const typename PinocchioModel<NJ>::VecN& qd,
                                         const typename PinocchioModel<NJ>::VecN& a,
                                         const typename PinocchioModel<NJ>::VecN& w) noexcept {
  return m.mcw_g(q, qd, a, w);
}
/// M(q) a + C(q, q̇) w + G(q) (NJ), and the observer's M(q) q̇ (`momentum`) and
/// C(q, q̇)ᵀ q̇ − G(q) (`drift`), all in one pass (see the member).
template <int NJ>
inline Eigen::Matrix<double, NJ, 1> mcw_g(const PinocchioModel<NJ>& m,
                                         const typename PinocchioModel<NJ>::VecN& q,
                                         const typename PinocchioModel<NJ>::VecN& qd,
                                         const typename PinocchioModel<NJ>::VecN& a,
                                         const typename PinocchioModel<NJ>::VecN& w,
                                         typename PinocchioModel<NJ>::VecN& momentum,
                                         typename PinocchioModel<NJ>::VecN& drift) noexcept {
  return m.mcw_g_momentum(q, qd, a, w, momentum, drift);
}
/// λmin of M over the joint range (sampled at configure time, armature included).
template <int NJ>
inline double min_inertia_eigenvalue(const PinocchioModel<NJ>& m) noexcept {
  return m.lambda_min();
}

}  // namespace armctl
