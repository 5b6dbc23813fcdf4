// bind_per_node.hpp — private to armctl_core: one dispatch over the node counts N for the
// binders that define a module function once per networked controller class.
//
// Each of the paper's two controllers (backstepping, sec. 3.1; FV, sec. 3.2) is a class
// template over its RBF node count N, bound for every N of kNodeCounts (bind_convert.hpp).
// A module function taking a controller (time_step, simulate_segment) is therefore defined once
// per class, as a pybind11 overload: for_each_networked_controller calls
// `binder(Tag<Ctrl>{})` for BacksteppingController<N> and then FVController<N>, each over every N
// in order, so the overloads are registered in the same order wherever it is used.
#pragma once

#include <utility>

#include "bind_convert.hpp"

namespace armctl_py {

/// Carries a controller type to a generic lambda: `[&](auto tag) { using Ctrl = typename
/// decltype(tag)::type; ... }` (C++17 has no template lambdas).
template <class T>
struct Tag {
  using type = T;
};

/// Calls `binder(Tag<BacksteppingController<N>>{})` for every N of `Ns`, then
/// `binder(Tag<FVController<N>>{})` for every N.
template <class Binder, int... Ns>
void for_each_networked_controller(Binder&& binder, std::integer_sequence<int, Ns...>) {
  (binder(Tag<armctl::BacksteppingController<Ns>>{}), ...);
  (binder(Tag<armctl::FVController<Ns>>{}), ...);
}

/// The same over the node counts the module binds (kNodeCounts).
template <class Binder>
void for_each_networked_controller(Binder&& binder) {
  for_each_networked_controller(std::forward<Binder>(binder), kNodeCounts{});
}

}  // namespace armctl_py
