// bench_pinocchio.cpp — what the Pinocchio model costs per control step on the Panda (fingers
// locked, 7 joints, armature 0.1): Pinocchio's algorithms one by one and armctl's
// PinocchioModel<7> free functions (dynamics_terms = crba + computeCoriolisMatrix +
// computeGeneralizedGravity, the M, C, G a controller step of sec. 3 needs).
//
//   armctl_bench_pinocchio [--quick] [--json PATH] [URDF]
//
// Estimator (as armctl_bench's "batch"): each sample times B = 16 consecutive calls with two
// clock reads and divides by B; the inputs cycle through 64 random states within the joint
// limits (so no call sees the previous one's q). Reported: median, p99, min over the samples of
// each of 5 rounds pooled (bench_util.hpp statistics), as JSON on stdout or in PATH.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "armctl/backstepping_controller.hpp"
#include "armctl/fv_controller.hpp"
#include "armctl/pinocchio_urdf.hpp"
#include "bench_util.hpp"

namespace {

using armctl_bench::util::Clock;
using armctl_bench::util::do_not_optimize;
using armctl_bench::util::ns_between;
using V7 = Eigen::Matrix<double, 7, 1>;

struct Config {
  int rounds = 5;
  std::size_t samples = 4000;  // per round
  int batch = 16;
};

struct Inputs {
  std::vector<V7> q, qd, tau;
};

template <class F>
armctl_bench::util::Stats time_it(const Config& cfg, const Inputs& in, F&& f) {
  std::vector<double> all;
  const std::size_t n_in = in.q.size();
  std::size_t k = 0;
  for (int r = 0; r < cfg.rounds; ++r) {
    for (std::size_t i = 0; i < cfg.samples / 10; ++i) f(k++ % n_in);  // warm-up
    for (std::size_t s = 0; s < cfg.samples; ++s) {
      const auto t0 = Clock::now();
      for (int b = 0; b < cfg.batch; ++b) f(k++ % n_in);
      const auto t1 = Clock::now();
      all.push_back(ns_between(t0, t1) / cfg.batch);
    }
  }
  return armctl_bench::util::stats(std::move(all));
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  std::string json_path, urdf;
#ifdef ARMCTL_PANDA_URDF
  urdf = ARMCTL_PANDA_URDF;
#endif
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      cfg.rounds = 1, cfg.samples = 200;
    } else if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json_path = argv[++i];
    } else {
      urdf = argv[i];
    }
  }
  if (urdf.empty()) {
    std::fprintf(stderr, "armctl_bench_pinocchio: give the Panda URDF path\n");
    return 2;
  }
  armctl::UrdfSpec spec;
  spec.urdf = urdf;
  spec.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  const auto model = armctl::load_pinocchio_model<7>(spec, V7::Constant(0.1));
  const pinocchio::Model& pm = model.pinocchio_model();
  pinocchio::Data pd(pm);

  Inputs in;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-2.0, 2.0);
  const V7 lo = model.lower_position_limit(), hi = model.upper_position_limit();
  for (int k = 0; k < 64; ++k) {
    V7 q, qd, tau;
    for (int i = 0; i < 7; ++i) q(i) = lo(i) + (hi(i) - lo(i)) * u(rng), qd(i) = s(rng), tau(i) = 5 * s(rng);
    in.q.push_back(q), in.qd.push_back(qd), in.tau.push_back(tau);
  }
  const V7 zero = V7::Zero();
  using Ref = Eigen::Ref<const Eigen::VectorXd>;

  std::vector<std::pair<std::string, armctl_bench::util::Stats>> rows;
  rows.emplace_back("pinocchio::crba", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(pinocchio::crba(pm, pd, Ref(in.q[i]))(0, 0));
                    }));
  rows.emplace_back("pinocchio::computeCoriolisMatrix", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(
                          pinocchio::computeCoriolisMatrix(pm, pd, Ref(in.q[i]), Ref(in.qd[i]))(0, 0));
                    }));
  rows.emplace_back("pinocchio::computeGeneralizedGravity", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(pinocchio::computeGeneralizedGravity(pm, pd, Ref(in.q[i]))(0));
                    }));
  rows.emplace_back("pinocchio::rnea", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(
                          pinocchio::rnea(pm, pd, Ref(in.q[i]), Ref(in.qd[i]), Ref(zero))(0));
                    }));
  rows.emplace_back("pinocchio::aba", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(
                          pinocchio::aba(pm, pd, Ref(in.q[i]), Ref(in.qd[i]), Ref(in.tau[i]))(0));
                    }));
  rows.emplace_back("armctl inertia (crba, symmetrised)", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(inertia(model, in.q[i])(0, 0));
                    }));
  rows.emplace_back("armctl dynamics_terms (M, C, G)", time_it(cfg, in, [&](std::size_t i) {
                      const auto t = dynamics_terms(model, in.q[i], in.qd[i]);
                      do_not_optimize(t.M(0, 0) + t.C(0, 0) + t.G(0));
                    }));
  rows.emplace_back("armctl mcw_g (M a + C w + G, one pass)", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(mcw_g(model, in.q[i], in.qd[i], in.tau[i], in.qd[(i + 1) % 64])(0));
                    }));
  rows.emplace_back("armctl forward_dynamics (aba)", time_it(cfg, in, [&](std::size_t i) {
                      do_not_optimize(forward_dynamics(model, in.q[i], in.qd[i], in.tau[i], zero)(0));
                    }));

  // The laws' steps at n = 7 (N = 7 nodes) on the 60 % nominal model, the goal being at most
  // 1.5x the matrix terms they need (crba + computeCoriolisMatrix + computeGeneralizedGravity)
  // timed above in this same run. Inputs near the reference keep the adaptive state bounded;
  // steps that did not return ok are counted and reported (they would be the cheap fault path).
  const auto nominal = model.scaled(0.6);
  std::vector<armctl::ReferenceSampleT<7>> refs(in.q.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    refs[k].xd = in.q[k] + 0.01 * in.qd[k];
    refs[k].xd_dot = 0.5 * in.qd[k];
    refs[k].xd_ddot = 0.1 * in.tau[k];
  }
  long not_ok = 0;
  armctl::FVController<7, armctl::PinocchioModel<7>> fv{
      armctl::FVParams<7, armctl::PinocchioModel<7>>(nominal)};
  armctl::BacksteppingController<7, armctl::PinocchioModel<7>> bs{
      armctl::BacksteppingParams<7, armctl::PinocchioModel<7>>(nominal)};
  V7 tau_out;
  double t_fv = 0.0, t_bs = 0.0;
  rows.emplace_back("armctl FV step (N = 7)", time_it(cfg, in, [&](std::size_t i) {
                      not_ok += fv.step(t_fv += 1e-3, in.q[i], in.qd[i], refs[i], 1e-3, tau_out) !=
                                armctl::Status::ok;
                      do_not_optimize(tau_out(0));
                    }));
  rows.emplace_back("armctl backstepping step (N = 7)", time_it(cfg, in, [&](std::size_t i) {
                      not_ok += bs.step(t_bs += 1e-3, in.q[i], in.qd[i], refs[i], 1e-3, tau_out) !=
                                armctl::Status::ok;
                      do_not_optimize(tau_out(0));
                    }));
  std::fprintf(stderr, "steps that did not return ok: %ld\n", not_ok);

  std::string json = "{\"robot\": \"panda (fingers locked, armature 0.1)\", \"batch\": " +
                     std::to_string(cfg.batch) + ", \"results\": {";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    json += (r ? ", " : "") + std::string("\"") + rows[r].first + "\": " +
            armctl_bench::util::stats_json(rows[r].second);
    std::fprintf(stderr, "%-40s median %8.1f ns  p99 %8.1f ns  min %8.1f ns\n",
                 rows[r].first.c_str(), rows[r].second.median, rows[r].second.p99,
                 rows[r].second.min);
  }
  json += "}}\n";
  if (json_path.empty()) {
    std::fputs(json.c_str(), stdout);
  } else {
    std::ofstream(json_path) << json;
  }
  return 0;
}
