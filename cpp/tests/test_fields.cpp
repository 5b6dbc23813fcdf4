// test_fields (doctest): the field lists of fields.hpp and the validator derived from them —
// one case per rule kind (the accepted and refused values written out here, not read from the
// lists), the dotted path of a nested field, and the message text.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "armctl/armctl.hpp"

using armctl::invalid_field;
namespace fields = armctl::fields;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
std::string bad(const T& v) {
  const char* f = invalid_field(v);
  return f == nullptr ? std::string() : std::string(f);
}

template <class T>
std::string message(const T& v, const char* root) {
  fields::Problem p;
  if (!fields::first_problem(v, p)) return "";
  char buf[512];
  fields::describe(p, root, buf, sizeof buf);
  return buf;
}

/// Names of the fields of T, in list order (a visitor that records every descriptor).
template <class T>
struct Names {
  std::vector<std::string> out;
  template <class D>
  void operator()(const D& d) { out.emplace_back(d.name); }
};
template <class T>
std::vector<std::string> names_of() {
  Names<T> n;
  T::visit_fields(n);
  return n.out;
}
}  // namespace

TEST_CASE("defaults of every struct are valid") {
  CHECK(bad(armctl::ArmParams{}).empty());
  CHECK(bad(armctl::DisturbanceParams{}).empty());
  CHECK(bad(armctl::SinusoidReference{}).empty());
  CHECK(bad(armctl::ReferenceSample{}).empty());
  CHECK(bad(armctl::SafetyParams{}).empty());
  CHECK(bad(armctl::DisturbanceObserverParams{}).empty());
  CHECK(bad(armctl::FVParams<7>{}).empty());
  CHECK(bad(armctl::FVParams<7>::hardened(1e-3)).empty());
  CHECK(bad(armctl::BacksteppingParams<7>{}).empty());
  CHECK(bad(armctl::PDParams{}).empty());
  CHECK(bad(armctl::ComputedTorqueParams{}).empty());
  CHECK(bad(armctl::SimSettings{}).empty());
}

TEST_CASE("field lists name every member in definition order") {
  CHECK(names_of<armctl::ArmParams>() ==
        std::vector<std::string>{"m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g"});
  CHECK(names_of<armctl::SimSettings>() ==
        std::vector<std::string>{"dt", "substeps", "duration", "q0", "qd0"});
  CHECK(names_of<armctl::PDParams>() ==
        std::vector<std::string>{"kp", "kd", "nominal", "safety"});
  const auto fv = names_of<armctl::FVParams<7>>();
  CHECK(fv.size() == 20);
  CHECK(fv.front() == "r1");
  CHECK(fv.back() == "hardened_dt");
}

TEST_CASE("positive: finite and > 0") {
  armctl::ArmParams a;
  for (double v : {0.0, -1.0, kNaN, kInf, -kInf}) {
    a.m1 = v;
    CHECK(bad(a) == "m1");
  }
  a.m1 = 1e-300;
  CHECK(bad(a).empty());
}

TEST_CASE("non_negative: finite and >= 0") {
  armctl::ArmParams a;
  a.g = 0.0;
  CHECK(bad(a).empty());
  for (double v : {-1e-300, kNaN, kInf}) {
    a.g = v;
    CHECK(bad(a) == "g");
  }
}

TEST_CASE("finite: any finite value, per entry for vectors and matrices") {
  armctl::DisturbanceParams d;
  d.F(1, 0) = -1e300;
  CHECK(bad(d).empty());
  d.F(1, 0) = kInf;
  CHECK(bad(d) == "F");
  CHECK(message(d, "DisturbanceParams") ==
        "DisturbanceParams.F: every entry must be finite (got inf at entry 1)");
  armctl::DisturbanceParams e;
  e.fd_frequency = kNaN;
  CHECK(message(e, "DisturbanceParams") ==
        "DisturbanceParams.fd_frequency: must be finite (got nan)");
}

TEST_CASE("positive_or_inf: > 0, +inf allowed, never NaN") {
  armctl::SafetyParams s;
  s.tau_max = armctl::Vec2(kInf, 5.0);
  CHECK(bad(s).empty());
  for (double v : {0.0, -kInf, kNaN}) {
    s.tau_max(1) = v;
    CHECK(bad(s) == "tau_max");
  }
  armctl::DisturbanceObserverParams o;
  o.d_max = 0.0;
  CHECK(bad(o) == "d_max");
}

TEST_CASE("non_negative_or_inf: >= 0, +inf allowed") {
  armctl::SafetyParams s;
  s.qd_max = armctl::Vec2(0.0, kInf);
  CHECK(bad(s).empty());
  s.qd_max(0) = -1.0;
  CHECK(bad(s) == "qd_max");
  CHECK(message(s, "SafetyParams") ==
        "SafetyParams.qd_max: every entry must be >= 0 (inf allowed) (got -1 at entry 0)");
}

TEST_CASE("lower_end and upper_end: an interval that accepts some value") {
  armctl::FVParams<7> p;
  p.a_min = -kInf;
  p.a_max = kInf;
  CHECK(bad(p).empty());
  p.a_min = 3.0;
  p.a_max = 3.0;  // a one-point interval is fine
  CHECK(bad(p).empty());
  p.a_max = 2.0;  // below its sibling a_min: the error names a_max (the field checked)
  CHECK(bad(p) == "a_max");
  CHECK(message(p, "FVParams_N7") ==
        "FVParams_N7.a_max: must be >= a_min and not -inf (+inf allowed) (got 2)");
  p.a_max = 5.0;
  p.a_min = kInf;
  CHECK(bad(p) == "a_min");
  CHECK(message(p, "FVParams_N7") == "FVParams_N7.a_min: must not be NaN or +inf (got inf)");
  p.a_min = kNaN;
  CHECK(bad(p) == "a_min");
  p.a_min = -kInf;
  p.a_max = -kInf;
  CHECK(bad(p) == "a_max");
  // Per entry for vectors: q_max_i >= q_min_i.
  armctl::SafetyParams s;
  s.q_min = armctl::Vec2(-1.0, 0.5);
  s.q_max = armctl::Vec2(1.0, 0.4);
  CHECK(bad(s) == "q_max");
  s.q_max(1) = 0.5;
  CHECK(bad(s).empty());
}

TEST_CASE("range with open and closed ends") {
  armctl::SimSettings s;
  s.dt = armctl::kMaxDt;
  s.duration = armctl::kMaxDt;
  CHECK(bad(s).empty());
  s.dt = std::nextafter(armctl::kMaxDt, kInf);
  CHECK(bad(s) == "dt");
  s.dt = 0.0;
  CHECK(bad(s) == "dt");
  CHECK(message(s, "SimSettings") ==
        "SimSettings.dt: must be finite, > 0 and <= 3600 s (kMaxDt) (got 0)");
  armctl::FVParams<7> p;
  p.hardened_dt = 0.0;  // closed lower end
  CHECK(bad(p).empty());
  p.hardened_dt = -1e-9;
  CHECK(bad(p) == "hardened_dt");
}

TEST_CASE("at_least a sibling, and an extra whole-object condition") {
  armctl::SimSettings s;
  s.dt = 0.1;
  s.duration = 0.05;
  CHECK(bad(s) == "duration");
  s.duration = 0.1;
  CHECK(bad(s).empty());
  s.dt = 1e-9;
  s.duration = 1e9 * 1e-9 * 1.5;  // 1.5e9 periods: above kMaxPeriods
  CHECK(bad(s) == "duration");
  CHECK(message(s, "SimSettings").find("at most 1e9 control periods") != std::string::npos);
}

TEST_CASE("int range") {
  armctl::SimSettings s;
  s.substeps = 1;
  CHECK(bad(s).empty());
  s.substeps = armctl::kMaxSubsteps;
  CHECK(bad(s).empty());
  s.substeps = 0;  // from the rate (substeps_for_rate)
  CHECK(bad(s).empty());
  s.substeps = -1;
  CHECK(bad(s) == "substeps");
  CHECK(message(s, "SimSettings") ==
        "SimSettings.substeps: must be an int in [0, 1000000] (got -1)");
  s.substeps = armctl::kMaxSubsteps + 1;
  CHECK(bad(s) == "substeps");
}

TEST_CASE("enums: only the listed values") {
  armctl::SafetyParams s;
  s.fault_torque = static_cast<armctl::FaultTorque>(7);
  CHECK(bad(s) == "fault_torque");
  armctl::BacksteppingParams<7> b;
  b.W_projection = static_cast<armctl::WeightProjection>(-1);
  CHECK(bad(b) == "W_projection");
  b.W_projection = armctl::WeightProjection::ball;
  CHECK(bad(b).empty());
}

TEST_CASE("a nested group: top-level name from invalid_field, full path in the message") {
  armctl::FVParams<7> p;
  p.safety.tau_max(0) = kNaN;
  CHECK(bad(p) == "safety");
  fields::Problem pr;
  REQUIRE(fields::first_problem(p, pr));
  CHECK(pr.depth == 2);
  CHECK(std::string(pr.path[0]) == "safety");
  CHECK(std::string(pr.path[1]) == "tau_max");
  CHECK(message(p, "FVParams_N7") ==
        "FVParams_N7.safety.tau_max: every entry must be > 0 (inf allowed) (got nan at entry 0)");
  armctl::PDParams pd;
  pd.nominal.I2 = -1.0;
  CHECK(bad(pd) == "nominal");
  CHECK(message(pd, "PDParams") == "PDParams.nominal.I2: must be finite and > 0 (got -1)");
  CHECK(message(pd, "") == "nominal.I2: must be finite and > 0 (got -1)");
}

TEST_CASE("the hardened cap follows nominal and r1") {
  auto p = armctl::FVParams<7>::hardened(1e-3);
  CHECK(bad(p).empty());
  p.r1 *= 0.5;  // the cap grows: still valid
  CHECK(bad(p).empty());
  p.r1 *= 4.0;  // the cap shrinks below robust_gain_max
  CHECK(bad(p) == "robust_gain_max");
  CHECK(message(p, "FVParams_N7").find("hardened") != std::string::npos);
  p.hardened_dt = 0.0;  // not the preset any more: no cap
  CHECK(bad(p).empty());
}

TEST_CASE("describe truncates into a short buffer and reports the length it wanted") {
  armctl::ArmParams a;
  a.m2 = kNaN;
  fields::Problem pr;
  REQUIRE(fields::first_problem(a, pr));
  char buf[8];
  const int want = fields::describe(pr, "ArmParams", buf, sizeof buf);
  CHECK(std::string(buf) == "ArmPara");
  CHECK(want == int(std::string("ArmParams.m2: must be finite and > 0 (got nan)").size()));
}
