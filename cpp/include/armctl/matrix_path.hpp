// armctl/matrix_path.hpp — a model seen through its matrices only: MatrixPath<Model> forwards
// M, C, G, the forward dynamics and λmin of `Model` but not its one-pass mcw_g (one_pass.hpp),
// so a law on MatrixPath<Model> evaluates (9) and (19) from M̄, C̄, Ḡ as matrices
// (dynamics_terms), as it does for a model without the pass. For comparisons and benchmarks of
// the two paths on the same model (cpp/tests/test_mcw_laws.cpp, bench/bench_pinocchio.cpp).
// Every function is real-time safe when the wrapped model's are.
#pragma once

#include "armctl/model.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// `Model` (n = dof_v<Model> joints) without its one-pass hook: the matrix path of the laws.
template <class Model>
struct MatrixPath {
  static constexpr int kDof = dof_v<Model>;  ///< joint count n
  Model model;                               ///< the wrapped model
};

/// M(q) (n×n) of the wrapped model. q: joint positions (n).
template <class Model>
inline Mat<dof_v<Model>> inertia(const MatrixPath<Model>& m, const Vec<dof_v<Model>>& q) noexcept {
  return inertia(m.model, q);
}
/// C(q, q̇) (n×n) of the wrapped model. q, qd: positions and velocities (n).
template <class Model>
inline Mat<dof_v<Model>> coriolis(const MatrixPath<Model>& m, const Vec<dof_v<Model>>& q,
                                  const Vec<dof_v<Model>>& qd) noexcept {
  return coriolis(m.model, q, qd);
}
/// G(q) (n) of the wrapped model.
template <class Model>
inline Vec<dof_v<Model>> gravity(const MatrixPath<Model>& m, const Vec<dof_v<Model>>& q) noexcept {
  return gravity(m.model, q);
}
/// M, C and G of one state (the wrapped model's dynamics_terms).
template <class Model>
inline DynamicsTerms<dof_v<Model>> dynamics_terms(const MatrixPath<Model>& m,
                                                  const Vec<dof_v<Model>>& q,
                                                  const Vec<dof_v<Model>>& qd) noexcept {
  return dynamics_terms(m.model, q, qd);
}
/// (1): q̈ (n) of the wrapped model for τ and the disturbance f (n each).
template <class Model>
inline Vec<dof_v<Model>> forward_dynamics(const MatrixPath<Model>& m, const Vec<dof_v<Model>>& q,
                                          const Vec<dof_v<Model>>& qd,
                                          const Vec<dof_v<Model>>& tau,
                                          const Vec<dof_v<Model>>& f) noexcept {
  return forward_dynamics(m.model, q, qd, tau, f);
}
/// λmin of M over the joint range (the wrapped model's).
template <class Model>
inline double min_inertia_eigenvalue(const MatrixPath<Model>& m) noexcept {
  return min_inertia_eigenvalue(m.model);
}

}  // namespace armctl
