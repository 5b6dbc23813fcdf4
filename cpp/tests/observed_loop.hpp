// observed_loop.hpp — the set-up shared by the allocation-free loop tests of n joints
// (test_n_joint on the 3-joint toy model, test_n_joint_panda on the Panda): the FV and
// backstepping controllers with the disturbance observer on (so its update runs in the region
// too), and a simulator output view over storage allocated before the region.
#pragma once

#include <new>

#include "armctl/armctl.hpp"

/// `params` with the lumped-disturbance observer switched on (any controller's params).
template <class Params>
Params with_observer(Params params) {
  params.observer.enabled = true;
  return params;
}

/// FV with NF nodes and backstepping with NB nodes, both on the nominal model `nominal` (of
/// type Model, n joints) with the disturbance observer on; every other parameter the default.
template <int NF, int NB, class Model>
struct ObservedControllers {
  armctl::FVController<NF, Model> fv;
  armctl::BacksteppingController<NB, Model> bs;
  explicit ObservedControllers(const Model& nominal)
      : fv(with_observer(armctl::FVParams<NF, Model>(nominal))),
        bs(with_observer(armctl::BacksteppingParams<NB, Model>(nominal))) {}
};

/// Points q, tau and mu of `view` at the first `rows` rows of `storage` (each (rows, NJ),
/// allocated beforehand, e.g. by an owned simulate() run); the other signals stay unrecorded.
template <int NJ>
void map_q_tau_mu(armctl::SimOutputViewT<NJ>& view, armctl::SimResultT<NJ>& storage, int rows) {
  using View = armctl::SimOutputViewT<NJ>;
  new (&view.q) typename View::MapN(storage.q.data(), rows, NJ);
  new (&view.tau) typename View::MapN(storage.tau.data(), rows, NJ);
  new (&view.mu) typename View::MapN(storage.mu.data(), rows, NJ);
}
