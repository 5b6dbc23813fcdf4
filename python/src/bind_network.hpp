// bind_network.hpp — private to armctl_core: the RBF network classes RbfNetwork_N<N>_In<In>.
#pragma once

#include <cstring>
#include <string>

#include "bind_busy.hpp"
#include "bind_convert.hpp"
#include "bind_util.hpp"

namespace armctl_py {

inline const std::string kWidthRequirement =
    "every width must be finite and >= 1e-150 (kMinWidth)";

template <int N, int In>
py::object bind_network(py::module_& m, py::dict& registry) {
  using Net = armctl::RbfNetwork<N, In>;
  static const std::string name = "RbfNetwork_N" + std::to_string(N) + "_In" + std::to_string(In);
  py::class_<Net> cls(m, name.c_str(),
                      "Gaussian RBF network S_j(x) = exp(-|x - c_j|^2 / (2 b_j^2)) (sec. 2.2), "
                      "N nodes on In inputs fixed at compile time.");
  auto set_widths = [](Net& net, py::handle w) {
    if (!net.set_widths(to_fixed<N, 0>(w, "RbfNetwork.widths", false)))
      throw py::value_error("RbfNetwork.widths: " + kWidthRequirement);
  };
  cls.def(py::init([set_widths](OptVec centres, OptVec widths, Real width) {
            const double w = to_scalar(width, "RbfNetwork.width", false);
            if (!(std::isfinite(w) && w >= armctl::kMinWidth))
              throw py::value_error("RbfNetwork.width: must be finite and >= 1e-150 (kMinWidth)");
            Net net(w);
            if (!centres.is_none())
              net.set_centres(to_fixed<In, N>(centres, "RbfNetwork.centres"));
            if (!widths.is_none()) set_widths(net, widths);
            return net;
          }),
          py::arg("centres") = py::none(), py::arg("widths") = py::none(),
          py::arg("width") = py::float_(2.0),
          "centres: (In, N), column j is c_j (default: every coordinate of c_j is "
          "-1.5 + 3 j/(N-1)); widths: (N,), default all `width` (2.0); widths >= 1e-150.");
  cls.def_property(
      "centres", [](const Net& n) { return to_numpy_ro(n.centres(), false); },
      [](Net& n, Vec v) {
        check_not_busy(&n, "RbfNetwork.centres");
        n.set_centres(to_fixed<In, N>(v, "RbfNetwork.centres"));
      },
      "Centres (In, N), column j is c_j (read-only copy; assign the whole array).");
  cls.def_property(
      "widths", [](const Net& n) { return to_numpy_ro(n.widths(), true); },
      [set_widths](Net& n, Vec v) {
        check_not_busy(&n, "RbfNetwork.widths");
        set_widths(n, v);
      },
      "Widths b_j (N,) (read-only copy; assign the whole array).");
  cls.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  cls.def_property_readonly_static("n_inputs", [](py::object) { return In; });
  cls.def(
      "evaluate",
      [](const Net& n, Vec x) {
        const auto v = to_fixed<In, 0>(x, "x");
        Eigen::Matrix<double, N, 1> s = n.evaluate(v);
        py::array_t<double> out(N);
        std::memcpy(out.mutable_data(), s.data(), sizeof(double) * N);
        return out;
      },
      py::arg("x"), "S(x) (N,) for the input x (In,).");
  cls.def("__repr__", [](py::object self) {
    return name + "(centres=" + std::string(py::repr(self.attr("centres").attr("tolist")())) +
           ", widths=" + std::string(py::repr(self.attr("widths").attr("tolist")())) + ")";
  });
  cls.def(py::pickle(
      [](const Net& n) {
        return py::make_tuple(to_numpy_ro(n.centres(), false), to_numpy_ro(n.widths(), true));
      },
      [set_widths](py::tuple t) {
        if (t.size() != 2) throw py::value_error("RbfNetwork: bad pickle state");
        Net net;
        net.set_centres(to_fixed<In, N>(t[0], "RbfNetwork.centres"));
        set_widths(net, t[1]);
        return net;
      }));
  cls.def("__copy__", [](const Net& v) { return Net(v); });
  cls.def("__deepcopy__", [](const Net& v, py::dict) { return Net(v); }, py::arg("memo"));
  registry[py::make_tuple(N, In)] = cls;
  return cls;
}


}  // namespace armctl_py
