// bind_longrun.cpp — the resumable closed loop: SimCursor and simulate_segment().
//
// A long-horizon run (minutes of simulated time at 10 kHz) is cut into segments of at most
// `max_rows` samples; each call runs the next segment with the GIL released into NumPy arrays
// of max_rows rows allocated before the loop, and advances the cursor. Python keeps only
// per-window summaries of each segment (armctl.longrun), so memory stays at one segment
// whatever the horizon. Segments continued with the same controller, models and settings are
// bit-identical to one simulate() call over the whole duration (simulator.hpp).
#include "bind_common.hpp"
#include "bind_per_node.hpp"

namespace armctl_py {
namespace {

template <class Ctrl>
py::dict segment_py(Ctrl& ctrl, armctl::SimCursor& cur, py::handle max_rows_obj,
                    const armctl::ArmParams& arm, const armctl::DisturbanceParams& dist,
                    const armctl::SinusoidReference& ref, const armctl::SimSettings& set,
                    py::handle record_arg) {
  check_or_throw(arm, "ArmParams");
  check_or_throw(dist, "DisturbanceParams");
  check_or_throw(ref, "SinusoidReference");
  if (const char* bad = armctl::invalid_field(set)) {
    throw py::value_error(std::string("SimSettings.") + bad + ": invalid value");
  }
  if (PyBool_Check(max_rows_obj.ptr()) || !PyLong_Check(max_rows_obj.ptr()))
    throw py::type_error("max_rows: expected an int");
  const long long max_rows = max_rows_obj.cast<long long>();
  if (max_rows < 1 || max_rows > 100000000LL)
    throw py::value_error("max_rows: must be an int in [1, 1e8]");
  if (cur.started && cur.k > armctl::n_periods(set) + 1)
    throw py::value_error("cursor: its sample index is beyond these settings' duration");
  const std::array<bool, kSignals> record = parse_record(record_arg);
  SimArrays<Ctrl> a(std::int64_t{max_rows}, record);
  // The controller and the cursor are in use until the segment ends (another thread touching
  // either raises RuntimeError); the models and settings are copied, so a change from another
  // thread during the GIL-free loop cannot alter this segment (docs/REALTIME.md).
  BusyGuard busy_ctrl(&ctrl, sizeof(Ctrl), "simulate_segment");
  BusyGuard busy_cur(&cur, sizeof(cur), "simulate_segment");
  const armctl::ArmParams arm_c = arm;
  const armctl::DisturbanceParams dist_c = dist;
  const armctl::SinusoidReference ref_c = ref;
  const armctl::SimSettings set_c = set;
  armctl::SimStatus st;
  {
    py::gil_scoped_release release;
    st = armctl::simulate_into(arm_c, dist_c, ref_c, ctrl, set_c, cur, std::int64_t(max_rows),
                               a.view);
  }
  return a.result(st);
}

const char* const kSegmentDoc =
    "Runs the next segment (at most max_rows samples) of the closed loop from `cursor`, with "
    "the GIL released, and advances the cursor. Returns the dict of simulate() for the rows of "
    "this segment only ('status', 'failed_step' of this segment). Pass the same controller, "
    "models and settings to every segment of a run: the rows of all segments are then "
    "bit-identical to one simulate() over settings.duration. record (None: every signal) "
    "names the signals to keep, as in simulate(): the trajectory is the same bit for bit "
    "whatever is recorded, so segments of one run may record different signals.";

template <class Ctrl>
void def_segment(py::module_& m) {
  m.def(
      "simulate_segment",
      [](Ctrl& ctrl, armctl::SimCursor& cur, py::handle max_rows,
         const armctl::ArmParams& arm, const armctl::DisturbanceParams& dist,
         const armctl::SinusoidReference& ref, const armctl::SimSettings& set,
         py::handle record) {
        return segment_py(ctrl, cur, max_rows, arm, dist, ref, set, record);
      },
      py::arg("controller"), py::arg("cursor"), py::arg("max_rows"),
      py::arg("arm") = armctl::ArmParams{},
      py::arg("disturbance") = armctl::DisturbanceParams{},
      py::arg("reference") = armctl::SinusoidReference{},
      py::arg("settings") = armctl::SimSettings{}, py::kw_only(),
      py::arg("record") = py::none(), kSegmentDoc);
}

}  // namespace

void bind_longrun_all(py::module_& m) {
  using armctl::SimCursor;
  py::class_<SimCursor> c(
      m, "SimCursor",
      "Where a run continued segment by segment stands (simulate_segment): the next sample "
      "index k and the plant state q, qd, omega at t_k. A new cursor starts at k = 0 from "
      "settings.q0, qd0 and disturbance.omega0.");
  c.def(py::init<>());
  c.def_property_readonly("k", [](const SimCursor& s) { return s.k; },
                          "The next sample index to compute.");
  c.def_property_readonly("q", [](const SimCursor& s) { return vec_ro(s.q); }, "q at t_k.");
  c.def_property_readonly("qd", [](const SimCursor& s) { return vec_ro(s.qd); }, "qd at t_k.");
  c.def_property_readonly("omega", [](const SimCursor& s) { return vec_ro(s.omega); },
                          "omega at t_k.");
  c.def_property_readonly("started", [](const SimCursor& s) { return s.started; });
  c.def_property_readonly("done", [](const SimCursor& s) { return s.done; },
                          "True once the last sample was computed or the run stopped.");
  c.def_property_readonly("status", [](const SimCursor& s) {
    return std::string(armctl::status_name(s.status.status));
  }, "'ok', or why the run stopped.");
  c.def_property_readonly("failed_step", [](const SimCursor& s) { return s.status.failed_step; },
                          "The sample index where the run stopped, -1 when it did not.");
  c.def("__copy__", [](const SimCursor& v) { return SimCursor(v); });
  c.def("__deepcopy__", [](const SimCursor& v, py::dict) { return SimCursor(v); },
        py::arg("memo"));

  for_each_networked_controller(
      [&m](auto tag) { def_segment<typename decltype(tag)::type>(m); });
  def_segment<armctl::PDController>(m);
  def_segment<armctl::ComputedTorqueController>(m);
  def_segment<armctl::ZeroController>(m);
}

}  // namespace armctl_py
