// bench_pinocchio.cpp — what the Pinocchio model costs per control step on the Panda (fingers
// locked, 7 joints, armature 0.1): Pinocchio's algorithms one by one, armctl's PinocchioModel<7>
// free functions (dynamics_terms = crba + computeCoriolisMatrix + computeGeneralizedGravity, the
// M, C, G of sec. 3 as matrices; mcw_g, M a + C w + G in one pass), and the FV (19) and
// backstepping (9) steps at n = 7 on the one pass (the default for PinocchioModel,
// one_pass.hpp) against the same steps on the matrix path (MatrixPath, matrix_path.hpp), with
// the observer off and on (FV: the hardened preset).
//
//   armctl_bench_pinocchio [--quick] [--only TEXT] [--json PATH] [URDF]
//
// --only TEXT times only the measurements whose name contains TEXT (for instruction counts
// under callgrind: per call = (count of the run − count of a run with no match) / calls, with
// (samples + samples/10) × 16 calls per measurement and round; --quick: 3,520).
//
// Estimator (as armctl_bench's "batch"): each sample times B = 16 consecutive calls with two
// clock reads and divides by B; the inputs cycle through 64 random states within the joint
// limits (so no call sees the previous one's q). Interleaved: every round runs every
// measurement once (round-robin, 5 rounds), so a change of the machine's load during the run
// falls on all rows alike. Reported: median, p99, min over the samples of all rounds pooled
// (bench_util.hpp statistics), as JSON on stdout or in PATH.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "armctl/backstepping_controller.hpp"
#include "armctl/fv_controller.hpp"
#include "armctl/matrix_path.hpp"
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

/// The measurements, timed round-robin: add() registers one (its name and the call of input
/// i); run() gives every measurement one round of samples per round, in turn.
class Interleaved {
 public:
  Interleaved(const Config& cfg, std::size_t n_in, std::string only)
      : cfg_(cfg), n_in_(n_in), only_(std::move(only)) {}
  template <class F>
  void add(std::string name, F f) {
    if (!only_.empty() && name.find(only_) == std::string::npos) return;
    // one std::function call per batch of B calls (the calls themselves inlined)
    names_.push_back(std::move(name));
    batches_.emplace_back([f, this](std::size_t k0) mutable {
      for (int b = 0; b < cfg_.batch; ++b) f((k0 + b) % n_in_);
    });
  }
  std::vector<std::pair<std::string, armctl_bench::util::Stats>> run() {
    std::vector<std::vector<double>> samples(names_.size());
    std::vector<std::size_t> k(names_.size(), 0);
    for (int r = 0; r < cfg_.rounds; ++r) {
      for (std::size_t m = 0; m < names_.size(); ++m) {
        for (std::size_t i = 0; i < cfg_.samples / 10; ++i, k[m] += cfg_.batch) batches_[m](k[m]);
        for (std::size_t s = 0; s < cfg_.samples; ++s, k[m] += cfg_.batch) {
          const auto t0 = Clock::now();
          batches_[m](k[m]);
          const auto t1 = Clock::now();
          samples[m].push_back(ns_between(t0, t1) / cfg_.batch);
        }
      }
    }
    std::vector<std::pair<std::string, armctl_bench::util::Stats>> rows;
    for (std::size_t m = 0; m < names_.size(); ++m)
      rows.emplace_back(names_[m], armctl_bench::util::stats(std::move(samples[m])));
    return rows;
  }

 private:
  Config cfg_;
  std::size_t n_in_;
  std::string only_;
  std::vector<std::string> names_;
  std::vector<std::function<void(std::size_t)>> batches_;
};

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  std::string json_path, urdf, only;
#ifdef ARMCTL_PANDA_URDF
  urdf = ARMCTL_PANDA_URDF;
#endif
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      cfg.rounds = 1, cfg.samples = 200;
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      only = argv[++i];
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

  // The laws' steps at n = 7 (N = 7 nodes) on the 60 % nominal model. Inputs near the
  // reference keep the adaptive state bounded; steps that did not return ok are counted and
  // reported (they would be the cheap fault path).
  const auto nominal = model.scaled(0.6);
  using Panda = armctl::PinocchioModel<7>;
  using Matrices = armctl::MatrixPath<Panda>;
  const Matrices nominal_m{nominal};
  std::vector<armctl::ReferenceSampleT<7>> refs(in.q.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    refs[k].xd = in.q[k] + 0.01 * in.qd[k];
    refs[k].xd_dot = 0.5 * in.qd[k];
    refs[k].xd_ddot = 0.1 * in.tau[k];
  }
  long not_ok = 0;
  using FVP = armctl::FVParams<7, Panda>;
  using FVPm = armctl::FVParams<7, Matrices>;
  using BSP = armctl::BacksteppingParams<7, Panda>;
  using BSPm = armctl::BacksteppingParams<7, Matrices>;
  armctl::FVController<7, Panda> fv{FVP(nominal)}, fv_h{FVP::hardened(1e-3, FVP(nominal))};
  armctl::FVController<7, Matrices> fv_m{FVPm(nominal_m)},
      fv_hm{FVPm::hardened(1e-3, FVPm(nominal_m))};
  BSP bs_obs(nominal);
  bs_obs.observer.enabled = true;
  BSPm bs_obs_m(nominal_m);
  bs_obs_m.observer.enabled = true;
  armctl::BacksteppingController<7, Panda> bs{BSP(nominal)}, bs_o{bs_obs};
  armctl::BacksteppingController<7, Matrices> bs_m{BSPm(nominal_m)}, bs_om{bs_obs_m};
  V7 tau_out, mom, drift;
  // each controller its own clock, advanced by dt per call
  double t[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  auto stepper = [&](auto& ctl, double& tc) {
    return [&ctl, &tc, &in, &refs, &not_ok, &tau_out](std::size_t i) {
      not_ok += ctl.step(tc += 1e-3, in.q[i], in.qd[i], refs[i], 1e-3, tau_out) !=
                armctl::Status::ok;
      do_not_optimize(tau_out(0));
    };
  };

  Interleaved bench(cfg, in.q.size(), only);
  bench.add("pinocchio::crba", [&](std::size_t i) {
    do_not_optimize(pinocchio::crba(pm, pd, Ref(in.q[i]))(0, 0));
  });
  bench.add("pinocchio::computeCoriolisMatrix", [&](std::size_t i) {
    do_not_optimize(pinocchio::computeCoriolisMatrix(pm, pd, Ref(in.q[i]), Ref(in.qd[i]))(0, 0));
  });
  bench.add("pinocchio::computeGeneralizedGravity", [&](std::size_t i) {
    do_not_optimize(pinocchio::computeGeneralizedGravity(pm, pd, Ref(in.q[i]))(0));
  });
  bench.add("pinocchio crba + computeCoriolisMatrix + computeGeneralizedGravity",
            [&](std::size_t i) {
              pinocchio::crba(pm, pd, Ref(in.q[i]));
              pinocchio::computeCoriolisMatrix(pm, pd, Ref(in.q[i]), Ref(in.qd[i]));
              pinocchio::computeGeneralizedGravity(pm, pd, Ref(in.q[i]));
              do_not_optimize(pd.M(0, 0) + pd.C(0, 0) + pd.g(0));
            });
  bench.add("pinocchio::rnea", [&](std::size_t i) {
    do_not_optimize(pinocchio::rnea(pm, pd, Ref(in.q[i]), Ref(in.qd[i]), Ref(zero))(0));
  });
  bench.add("pinocchio::aba", [&](std::size_t i) {
    do_not_optimize(pinocchio::aba(pm, pd, Ref(in.q[i]), Ref(in.qd[i]), Ref(in.tau[i]))(0));
  });
  bench.add("armctl inertia (crba, symmetrised)", [&](std::size_t i) {
    do_not_optimize(inertia(model, in.q[i])(0, 0));
  });
  bench.add("armctl dynamics_terms (M, C, G)", [&](std::size_t i) {
    const auto tm = dynamics_terms(model, in.q[i], in.qd[i]);
    do_not_optimize(tm.M(0, 0) + tm.C(0, 0) + tm.G(0));
  });
  bench.add("armctl mcw_g (M a + C w + G, one pass)", [&](std::size_t i) {
    do_not_optimize(mcw_g(model, in.q[i], in.qd[i], in.tau[i], in.qd[(i + 1) % 64])(0));
  });
  bench.add("armctl mcw_g + observer terms (M qd, C^T qd - G, same pass)", [&](std::size_t i) {
    do_not_optimize(
        mcw_g(model, in.q[i], in.qd[i], in.tau[i], in.qd[(i + 1) % 64], mom, drift)(0) + mom(1) +
        drift(2));
  });
  bench.add("armctl forward_dynamics (aba)", [&](std::size_t i) {
    do_not_optimize(forward_dynamics(model, in.q[i], in.qd[i], in.tau[i], zero)(0));
  });
  bench.add("armctl FV step (N = 7), one pass", stepper(fv, t[0]));
  bench.add("armctl FV step (N = 7), matrix path", stepper(fv_m, t[1]));
  bench.add("armctl backstepping step (N = 7), one pass", stepper(bs, t[2]));
  bench.add("armctl backstepping step (N = 7), matrix path", stepper(bs_m, t[3]));
  bench.add("armctl FV step (N = 7), hardened (observer on), one pass", stepper(fv_h, t[4]));
  bench.add("armctl FV step (N = 7), hardened (observer on), matrix path", stepper(fv_hm, t[5]));
  bench.add("armctl backstepping step (N = 7), observer on, one pass", stepper(bs_o, t[6]));
  bench.add("armctl backstepping step (N = 7), observer on, matrix path", stepper(bs_om, t[7]));
  const auto rows = bench.run();
  std::fprintf(stderr, "steps that did not return ok: %ld\n", not_ok);

  std::string json = "{\"robot\": \"panda (fingers locked, armature 0.1)\", \"batch\": " +
                     std::to_string(cfg.batch) + ", \"results\": {";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    json += (r ? ", " : "") + std::string("\"") + rows[r].first + "\": " +
            armctl_bench::util::stats_json(rows[r].second);
    std::fprintf(stderr, "%-66s median %8.1f ns  p99 %8.1f ns  min %8.1f ns\n",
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
