// armctl/fields.hpp — the field lists of the parameter and settings structs, and the one
// validator derived from them.
//
// Every parameter/settings struct lists its fields ONCE, beside its definition, in a static
// function template visited by a visitor (the style of Drake's Serialize(Archive*)):
//
//   template <class V> static void visit_fields(V&& v) {
//     auto f = fields::of<FVParams>(v);
//     f("r1", &FVParams::r1, fields::positive(), "N m s/rad", "gain on s", "(19)");
//     f.group("safety", &FVParams::safety, "safety layer", "");
//   }
//
// (one row per field: name, member, rule, unit, meaning, equation; fields::of and Rows below).
//
// The default of a field is its member initializer. From the list come invalid_field() (the
// first invalid top-level field, or nullptr), first_problem() (the full dotted path, the rule
// and the offending value of the first invalid field) and describe() (the message text, written
// into a caller's buffer). The Python bindings derive their properties, docstrings, keyword
// constructor, __repr__, pickling and `__fields__` from the same lists. Nothing here allocates
// or throws.
#pragma once

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#include "armctl/joint_gains.hpp"
#include "armctl/types.hpp"

namespace armctl {
namespace fields {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// What a field holds (the `kind` of the Python `__fields__`).
/// per_joint: a diagonal gain (JointGains<n>, joint_gains.hpp), one entry per joint, each checked
/// against the rule and named `name[i]` in a message.
enum class Kind : int { real, integer, boolean, enumeration, vector, matrix, group, per_joint };

/// A requirement on a field's value (per entry for vectors and matrices). NaN is never
/// accepted; ±inf only when allow_inf (and then still subject to the bounds: a lower bound
/// "< +inf" refuses +inf). `text` is the requirement in words, as the error message says it
/// after "must be " (a text starting with "not " reads "must not be ...").
struct Rule {
  bool has_min = false, has_max = false;
  double min = 0.0, max = 0.0;
  bool min_inclusive = true, max_inclusive = true;
  const char* min_sibling = nullptr;  ///< value (per entry) >= this sibling field
  bool allow_inf = false;
  const char* text = "finite";

  constexpr Rule with_text(const char* t) const {
    Rule r = *this;
    r.text = t;
    return r;
  }
  constexpr Rule or_inf() const {
    Rule r = *this;
    r.allow_inf = true;
    return r;
  }
};

// --- the rule kinds ----------------------------------------------------------------------------

/// Finite (any sign).
constexpr Rule finite() { return Rule{}; }
/// Finite and > 0.
constexpr Rule positive() {
  Rule r;
  r.has_min = true;
  r.min_inclusive = false;
  r.text = "finite and > 0";
  return r;
}
/// Finite and >= 0.
constexpr Rule non_negative() {
  Rule r;
  r.has_min = true;
  r.text = "finite and >= 0";
  return r;
}
/// > 0, +inf allowed (a limit that is off at +inf).
constexpr Rule positive_or_inf() { return positive().or_inf().with_text("> 0 (inf allowed)"); }
/// >= 0, +inf allowed.
constexpr Rule non_negative_or_inf() {
  return non_negative().or_inf().with_text(">= 0 (inf allowed)");
}
/// Not NaN and not +inf: the lower end of an interval (-inf = no lower end). A lower end of
/// +inf would make every value fail the check, so it is refused.
constexpr Rule lower_end() {
  Rule r;
  r.has_max = true;
  r.max = kInf;
  r.max_inclusive = false;
  r.allow_inf = true;
  r.text = "not NaN or +inf";
  return r;
}
/// >= the sibling `lower` and not -inf (+inf = no upper end): the upper end of an interval.
constexpr Rule upper_end(const char* lower, const char* text) {
  Rule r;
  r.has_min = true;
  r.min = -kInf;
  r.min_inclusive = false;
  r.min_sibling = lower;
  r.allow_inf = true;
  r.text = text;
  return r;
}
/// Finite and >= the sibling field `lower`.
constexpr Rule at_least(const char* lower, const char* text) {
  Rule r;
  r.min_sibling = lower;
  r.text = text;
  return r;
}
/// Finite and in the interval from lo to hi (inclusive ends as given).
constexpr Rule range(double lo, bool lo_incl, double hi, bool hi_incl, const char* text) {
  Rule r;
  r.has_min = r.has_max = true;
  r.min = lo;
  r.max = hi;
  r.min_inclusive = lo_incl;
  r.max_inclusive = hi_incl;
  r.text = text;
  return r;
}
/// An integer in [lo, hi].
constexpr Rule int_range(double lo, double hi, const char* text) {
  return range(lo, true, hi, true, text);
}
/// Any value of a bool.
constexpr Rule any_bool() { return Rule{}.with_text("a bool"); }
/// One of the values of an enum (its enum_list).
constexpr Rule one_of(const char* text) { return Rule{}.with_text(text); }

/// The values of an enum a field accepts, with their names (names[i] names values[i]). Each enum
/// declares `constexpr fields::EnumList<E, K> enum_list(E)` beside itself (found by ADL).
template <class E, std::size_t K>
struct EnumList {
  E values[K];
  const char* names[K];
  static constexpr std::size_t size = K;
};

// --- descriptors -------------------------------------------------------------------------------

/// A leaf field: a member of type M (double, int, bool, an enum, an Eigen vector or matrix).
/// `extra`, when set, is a whole-object condition on this field (e.g. duration/dt <= 1e9)
/// checked after the rule; its failure is reported with the same rule text.
template <class T, class M>
struct Field {
  const char* name;
  M T::*member;
  Rule rule;
  const char* unit;
  const char* doc;
  const char* equation;
  bool (*extra)(const T&) = nullptr;

  constexpr Field also(bool (*f)(const T&)) const {
    Field g = *this;
    g.extra = f;
    return g;
  }
};

/// A nested struct: validated recursively (named by a dotted path) when it has a field list;
/// one without (the RBF network, which keeps its own invariants through its setters) is always
/// valid for the validator and bound as a whole object.
template <class T, class M>
struct Group {
  const char* name;
  M T::*member;
  const char* doc;
  const char* equation;
};

template <class T, class M>
constexpr Field<T, M> field(const char* name, M T::*member, Rule rule, const char* unit,
                            const char* doc, const char* equation) {
  return Field<T, M>{name, member, rule, unit, doc, equation, nullptr};
}
template <class T, class M>
constexpr Group<T, M> group(const char* name, M T::*member, const char* doc,
                            const char* equation) {
  return Group<T, M>{name, member, doc, equation};
}

/// The rows of the field list of T, each handed to the visitor `v` as it is written:
///   f("m1", &ArmParams::m1, fields::positive(), "kg", "mass of link 1", "Table 1");
/// visits a leaf field (name, member, rule, unit, meaning, equation; an optional last argument
/// is the whole-object condition `extra` of Field), and
///   f.group("safety", &FVParams::safety, "safety layer", "");
/// a nested struct (name, member, meaning, equation). Made by of<T>(v).
template <class T, class V>
class Rows {
 public:
  explicit constexpr Rows(V& v) noexcept : v_(v) {}
  template <class M>
  void operator()(const char* name, M T::*member, Rule rule, const char* unit, const char* doc,
                  const char* equation, bool (*extra)(const T&) = nullptr) const {
    v_(Field<T, M>{name, member, rule, unit, doc, equation, extra});
  }
  template <class M>
  void group(const char* name, M T::*member, const char* doc, const char* equation) const {
    v_(Group<T, M>{name, member, doc, equation});
  }

 private:
  V& v_;
};
/// The rows of T's field list for the visitor `v`: `auto f = fields::of<T>(v);` opens a list.
template <class T, class V>
constexpr Rows<T, V> of(V& v) noexcept {
  return Rows<T, V>(v);
}

// --- traits ------------------------------------------------------------------------------------

template <class T, class = void>
struct has_fields : std::false_type {};
template <class T>
struct has_fields<T, std::void_t<decltype(T::visit_fields(std::declval<void (*)(int)>()))>>
    : std::true_type {};

template <class M>
struct is_eigen : std::false_type {};
template <int R, int C, int O, int MR, int MC>
struct is_eigen<Eigen::Matrix<double, R, C, O, MR, MC>> : std::true_type {};

template <class M>
struct is_per_joint : std::false_type {};
template <int NJ>
struct is_per_joint<JointGains<NJ>> : std::true_type {};

template <class M>
constexpr Kind kind_of() {
  if constexpr (std::is_same_v<M, double>) return Kind::real;
  else if constexpr (is_per_joint<M>::value) return Kind::per_joint;
  else if constexpr (std::is_same_v<M, bool>) return Kind::boolean;
  else if constexpr (std::is_same_v<M, int>) return Kind::integer;
  else if constexpr (std::is_enum_v<M>) return Kind::enumeration;
  else if constexpr (is_eigen<M>::value) return M::ColsAtCompileTime == 1 ? Kind::vector : Kind::matrix;
  else return Kind::group;
}

// --- the validator -----------------------------------------------------------------------------

inline constexpr int kMaxDepth = 4;

/// The first invalid field of an object: its dotted path (segments), the rule it breaks, and
/// the offending value (the first bad entry of a vector, with its index).
struct Problem {
  const char* path[kMaxDepth] = {};
  int depth = 0;
  const char* rule = nullptr;
  Kind kind = Kind::real;
  double got = 0.0;
  int index = -1;  ///< entry of a vector/matrix (column-major), -1 for scalars
  bool has_got = false;
  explicit operator bool() const noexcept { return depth > 0; }
};

namespace detail {

/// Value (entry i) of the real or vector field `name` of `obj`; false when there is none.
template <class T>
struct SiblingLookup {
  const T& obj;
  const char* name;
  int index;
  double value = 0.0;
  bool found = false;
  template <class M>
  void operator()(const Field<T, M>& f) noexcept {
    if (found || std::strcmp(f.name, name) != 0) return;
    if constexpr (std::is_same_v<M, double>) {
      value = obj.*(f.member);
      found = true;
    } else if constexpr (is_eigen<M>::value || is_per_joint<M>::value) {
      value = (obj.*(f.member)).coeff(index);
      found = true;
    }
  }
  template <class M>
  void operator()(const Group<T, M>&) noexcept {}
};

template <class T>
bool sibling_value(const T& obj, const char* name, int index, double& out) noexcept {
  SiblingLookup<T> s{obj, name, index};
  T::visit_fields(s);
  out = s.value;
  return s.found;
}

template <class T>
bool real_ok(const T& obj, const Rule& r, double v, int index) noexcept {
  if (std::isnan(v)) return false;
  if (std::isinf(v) && !r.allow_inf) return false;
  if (r.has_min && !(r.min_inclusive ? v >= r.min : v > r.min)) return false;
  if (r.has_max && !(r.max_inclusive ? v <= r.max : v < r.max)) return false;
  if (r.min_sibling != nullptr) {
    double lo = 0.0;
    if (sibling_value(obj, r.min_sibling, index < 0 ? 0 : index, lo) && !(v >= lo)) return false;
  }
  return true;
}

/// Every entry of `v` the same (NaN counts as equal to NaN).
template <class V>
bool uniform_entries(const V& v) noexcept {
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    const double a = v.coeff(i), b = v.coeff(0);
    if (!(a == b || (std::isnan(a) && std::isnan(b)))) return false;
  }
  return true;
}

template <class E>
bool enum_ok(E e) noexcept {
  constexpr auto list = enum_list(E{});
  for (E v : list.values)
    if (v == e) return true;
  return false;
}

template <class T>
struct Validator {
  const T& obj;
  Problem& out;
  bool done = false;

  template <class M>
  void operator()(const Field<T, M>& f) noexcept {
    if (done) return;
    const M& v = obj.*(f.member);
    bool ok = true;
    double got = 0.0;
    int index = -1;
    if constexpr (std::is_same_v<M, double>) {
      ok = real_ok(obj, f.rule, v, -1);
      got = v;
    } else if constexpr (std::is_same_v<M, int>) {
      ok = real_ok(obj, f.rule, static_cast<double>(v), -1);
      got = v;
    } else if constexpr (std::is_same_v<M, bool>) {
      ok = true;
    } else if constexpr (std::is_enum_v<M>) {
      ok = enum_ok(v);
      got = static_cast<double>(static_cast<int>(v));
    } else if constexpr (is_eigen<M>::value || is_per_joint<M>::value) {
      for (Eigen::Index i = 0; i < v.size() && ok; ++i) {
        if (!real_ok(obj, f.rule, v.coeff(i), int(i))) {
          ok = false;
          got = v.coeff(i);
          index = int(i);
        }
      }
    }
    if constexpr (is_per_joint<M>::value) {
      // A uniform gain (every joint the same bad value: the scalar spelling) is named without
      // an entry, "r1: must be ...", like the paper's scalar; otherwise "r1[i]".
      if (!ok && uniform_entries(v)) index = -1;
    }
    if (ok && f.extra != nullptr && !f.extra(obj)) {
      ok = false;
      if constexpr (std::is_arithmetic_v<M>) got = static_cast<double>(v);
    }
    if (!ok) {
      done = true;
      out.path[out.depth++] = f.name;
      out.rule = f.rule.text;
      out.kind = (is_per_joint<M>::value && index < 0) ? Kind::real : kind_of<M>();
      out.got = got;
      out.index = index;
      out.has_got = !std::is_same_v<M, bool>;
    }
  }

  template <class M>
  void operator()(const Group<T, M>& g) noexcept {
    if constexpr (has_fields<M>::value) check_group(g);
  }

  template <class M>
  void check_group(const Group<T, M>& g) noexcept {
    if (done) return;
    Problem inner;
    if (first_problem_into(obj.*(g.member), inner)) {
      done = true;
      out = inner;
      // Prepend this group's name to the inner path (depth is bounded by kMaxDepth).
      const int d = out.depth < kMaxDepth ? out.depth : kMaxDepth - 1;
      for (int i = d; i > 0; --i) out.path[i] = out.path[i - 1];
      out.path[0] = g.name;
      out.depth = d + 1;
    }
  }

  template <class U>
  static bool first_problem_into(const U& u, Problem& p) noexcept {
    Validator<U> v{u, p};
    U::visit_fields(v);
    return v.done;
  }
};

}  // namespace detail

/// The first invalid field of `obj` (in field-list order, groups recursively): true and `p`
/// filled, or false when every field is valid.
template <class T>
bool first_problem(const T& obj, Problem& p) noexcept {
  p = Problem{};
  return detail::Validator<T>::first_problem_into(obj, p);
}

/// Name of the first invalid top-level field of `obj` (a group's name when the bad field is
/// inside it), or nullptr when every field is valid.
template <class T>
const char* invalid_field_of(const T& obj) noexcept {
  Problem p;
  return first_problem(obj, p) ? p.path[0] : nullptr;
}

/// Writes the message for `p` into buf (at most n bytes, NUL-terminated; truncated if short):
/// "<root>.<path>: must be <rule> (got <value>)"; vectors and matrices read "every entry must
/// be ...", a per-joint gain names its entry, "<root>.r1[6]: must be ... (got <value>)", a rule
/// starting with "not " reads "must not be ...". Returns the length it wanted.
inline int describe(const Problem& p, const char* root, char* buf, std::size_t n) noexcept {
  if (n == 0) return 0;
  buf[0] = '\0';
  std::size_t len = 0;
  auto put = [&](const char* s) {
    const std::size_t k = std::strlen(s);
    if (len + 1 < n) {
      const std::size_t room = n - 1 - len;
      std::memcpy(buf + len, s, k < room ? k : room);
      buf[(len + k < n - 1) ? len + k : n - 1] = '\0';
    }
    len += k;
  };
  if (root != nullptr && *root != '\0') put(root);
  for (int i = 0; i < p.depth; ++i) {
    if (i > 0 || (root != nullptr && *root != '\0')) put(".");
    put(p.path[i]);
  }
  if (p.kind == Kind::per_joint && p.index >= 0) {
    char idx[24];
    std::snprintf(idx, sizeof idx, "[%d]", p.index);
    put(idx);
  }
  const char* rule = p.rule != nullptr ? p.rule : "valid";
  const bool entries = p.kind == Kind::vector || p.kind == Kind::matrix;
  put(entries ? ": every entry must " : ": must ");
  if (std::strncmp(rule, "not ", 4) == 0) {
    put("not be ");
    put(rule + 4);
  } else {
    put("be ");
    put(rule);
  }
  if (p.has_got) {
    char num[64];
    if (p.kind == Kind::integer || p.kind == Kind::enumeration) {
      std::snprintf(num, sizeof num, " (got %.0f)", p.got);
    } else if (p.index >= 0 && p.kind != Kind::per_joint) {
      std::snprintf(num, sizeof num, " (got %g at entry %d)", p.got, p.index);
    } else {
      std::snprintf(num, sizeof num, " (got %g)", p.got);
    }
    put(num);
  }
  return static_cast<int>(len);
}

/// The meaning of the `safety` group (safety.hpp) in every controller's field list.
inline constexpr const char* kSafetyDoc =
    "torque limits and accepted measurement ranges (not in the paper)";
/// The meaning of the `observer` group (disturbance_observer.hpp) in the adaptive controllers'.
inline constexpr const char* kObserverDoc = "the lumped-disturbance observer (not in the paper)";

/// The field list of a baseline's params (PDParams, ComputedTorqueParams: gains kp > 0 and
/// kd >= 0, the nominal model, the safety layer), with the units and meanings of its gains.
template <class P, class V>
void baseline_fields(V&& v, const char* kp_unit, const char* kp_doc, const char* kd_unit,
                     const char* kd_doc, const char* nominal_doc) {
  auto f = of<P>(v);
  f("kp", &P::kp, positive(), kp_unit, kp_doc, "");
  f("kd", &P::kd, non_negative(), kd_unit, kd_doc, "");
  f.group("nominal", &P::nominal, nominal_doc, "sec. 4");
  f.group("safety", &P::safety, kSafetyDoc, "");
}

}  // namespace fields

/// Name of the first invalid top-level field of any struct with a field list, or nullptr.
template <class T, std::enable_if_t<fields::has_fields<T>::value, int> = 0>
inline const char* invalid_field(const T& obj) noexcept {
  return fields::invalid_field_of(obj);
}

}  // namespace armctl
