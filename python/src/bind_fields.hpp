// bind_fields.hpp — private to armctl_core: ONE binder for every parameter/settings struct,
// driven by the struct's field list (armctl/fields.hpp).
//
// From the list come: a property per field (getter; a checked setter that validates the whole
// object on a copy and keeps the old value on error; a docstring made of the meaning, unit,
// rule, default and paper equation), the keyword constructor validated as a whole object
// (independent of keyword order), __repr__, pickling, __copy__/__deepcopy__ and the class
// attribute `__fields__` (a tuple of dicts, one per field, in definition order).
// Error messages: ValueError "<Class>.<dotted.path>: must be <rule> (got <value>)", written by
// the core's fields::describe, so C++ and Python say the same thing.
// Per-joint gains (armctl/joint_gains.hpp, kind "per_joint", shape (n,)): read as a float64
// array (n,), set from a real (every joint) or a sequence/array of n; a bad entry is named as
// "<Class>.r1[6]: must be ...", a wrong length "<Class>.r1: expected shape (7,) ...".
#pragma once

#include <cctype>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "bind_busy.hpp"
#include "bind_convert.hpp"

namespace armctl_py {

namespace fl = armctl::fields;

/// An Eigen vector/matrix field or a per-joint gain (both bound as NumPy arrays).
template <class M>
inline constexpr bool is_array_v = fl::is_eigen<M>::value || fl::is_per_joint<M>::value;

struct PerJointTag {
  static constexpr auto name = py::detail::const_name("float | numpy.typing.ArrayLike");
};
/// The setter argument of a per-joint gain: a real (every joint) or an array of n.
using PerJoint = Hinted<PerJointTag>;

/// The message for the first invalid field of v ("<root>.<path>: must be ..."), or "" when v
/// is valid.
template <class T>
std::string explain(const T& v, const std::string& root) {
  fl::Problem p;
  if (!fl::first_problem(v, p)) return "";
  char buf[1024];
  fl::describe(p, root.c_str(), buf, sizeof buf);
  return buf;
}

/// Depth of keyword construction in progress (whole-object check at its end, not per field).
inline int& deferred_checks() {
  static thread_local int depth = 0;
  return depth;
}
struct DeferChecks {
  DeferChecks() { ++deferred_checks(); }
  ~DeferChecks() { --deferred_checks(); }
};

/// ValueError naming the first invalid field of v (by its full dotted path from `root`).
template <class T>
void check_or_throw(const T& v, const std::string& root) {
  if (deferred_checks() > 0) return;
  const std::string e = explain(v, root);
  if (!e.empty()) throw py::value_error(e);
}

/// Field names and Python type hints of a bound struct, in definition order: the keyword
/// constructor's signature, __repr__ and pickling.
struct FieldInfo {
  std::string name, hint;
};

/// A binder-level consequence of setting one field, applied to the candidate copy before it is
/// validated (default: none). FVParams: on hardened params (hardened_dt > 0) a new r1 or nominal
/// recomputes robust_gain_max, the preset's cap for them.
template <class T>
void after_set(T&, const char*) {}
template <int N, class Model>
void after_set(armctl::FVParams<N, Model>& p, const char* name) {
  if (!(p.hardened_dt > 0.0)) return;
  const bool r1 = std::strcmp(name, "r1") == 0 && armctl::gains_valid(p.r1);
  const bool nominal =
      std::strcmp(name, "nominal") == 0 && armctl::invalid_model(p.nominal) == nullptr;
  if (r1 || nominal) p.robust_gain_max = armctl::hardened_robust_gain_max(p, p.hardened_dt);
}

/// The Python type hint of a field of type M (the keyword constructor's signature).
template <class M>
const char* hint_of() {
  if constexpr (std::is_same_v<M, double>) return "float";
  else if constexpr (std::is_same_v<M, int>) return "int";
  else if constexpr (std::is_same_v<M, bool>) return "bool";
  else if constexpr (fl::is_per_joint<M>::value) return "float | numpy.ndarray";
  else return "numpy.ndarray";
}

/// The argument type of the setter of a field of type M (a typed hint for signatures, stubs).
template <class M>
using ArgOf = std::conditional_t<
    std::is_same_v<M, double>, Real,
    std::conditional_t<
        std::is_same_v<M, int>, Int,
        std::conditional_t<std::is_same_v<M, bool>, Bool,
                           std::conditional_t<fl::is_per_joint<M>::value, PerJoint, Vec>>>>;

/// A field's value for Python: a float, int or bool, or a read-only array.
template <class M>
auto to_python(const M& v) {
  if constexpr (fl::is_eigen<M>::value) return to_numpy_ro(v, M::ColsAtCompileTime == 1);
  else if constexpr (fl::is_per_joint<M>::value) return to_numpy_ro(v.diag(), true);
  else return v;
}

/// A Python value as a field of type M, or TypeError/ValueError naming `path` (the rule gives
/// an int field's range; values are otherwise checked by the validator, on the whole object).
template <class M>
M from_python(py::handle v, const std::string& path, const fl::Rule& r) {
  if constexpr (std::is_same_v<M, double>) {
    return to_scalar(v, path.c_str(), false);
  } else if constexpr (std::is_same_v<M, int>) {
    return int(to_int(v, path, static_cast<long long>(r.min), static_cast<long long>(r.max)));
  } else if constexpr (std::is_same_v<M, bool>) {
    return to_bool(v, path);
  } else if constexpr (fl::is_per_joint<M>::value) {
    // A real sets every joint; otherwise a sequence/array of n (entries checked by the
    // validator, which names the entry).
    const bool scalar = py::isinstance<py::array>(v)
                            ? py::reinterpret_borrow<py::array>(v).ndim() == 0
                            : !py::isinstance<py::sequence>(v);
    if (scalar) return M(to_scalar(v, path.c_str(), false));
    return M(to_fixed<M::RowsAtCompileTime, 0>(v, path.c_str(), false));
  } else {
    constexpr int cols = M::ColsAtCompileTime;
    return to_fixed<M::RowsAtCompileTime, (cols == 1 ? 0 : cols)>(v, path.c_str(), false);
  }
}

/// Name of an enum value (its enum_list, fields.hpp), or "" when it is none of them.
template <class E>
const char* enum_name(E e) {
  constexpr auto list = enum_list(E{});
  for (std::size_t i = 0; i < list.size; ++i)
    if (list.values[i] == e) return list.names[i];
  return "";
}

/// The object a binder starts from (defaults, keyword construction): T{}, or a specialization
/// for a type without a default constructor (bind_model.hpp).
template <class T, class = void>
struct DefaultOf {
  static T make() { return T{}; }
};

/// Binds the fields of T on `cls` from T::visit_fields, and collects `__fields__`.
template <class T>
struct FieldBinder {
  py::class_<T>& cls;
  std::string cname;
  std::vector<FieldInfo> info;
  py::list described;
  T defaults = DefaultOf<T>::make();

  /// One entry of `__fields__` (the keys of the schema, in its order); rule, bounds and
  /// choices are filled in by the caller for the kinds that have them.
  static py::dict entry(const char* name, const char* kind, const std::string& type,
                        py::object def, py::object shape, const char* unit, const char* doc,
                        const char* equation) {
    return py::dict(py::arg("name") = name, py::arg("kind") = kind, py::arg("type") = type,
                    py::arg("default") = def, py::arg("shape") = shape, py::arg("unit") = unit,
                    py::arg("rule") = "", py::arg("min") = py::none(),
                    py::arg("max") = py::none(), py::arg("min_inclusive") = false,
                    py::arg("max_inclusive") = false, py::arg("allow_inf") = false,
                    py::arg("choices") = py::none(), py::arg("doc") = doc,
                    py::arg("equation") = equation, py::arg("settable") = true);
  }

  static std::string docstring(const char* doc, const char* unit, const char* rule,
                               const std::string& def, const char* equation, bool array) {
    std::string s = doc;
    if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
    s += ".";
    if (*unit != '\0') s += std::string(" Unit: ") + unit + ".";
    if (rule != nullptr && *rule != '\0') s += std::string(" Must be ") + rule + ".";
    if (!def.empty()) s += " Default: " + def + ".";
    s += (*equation != '\0') ? std::string(" Paper: ") + equation + "." : " Not in the paper.";
    if (array) s += " (A read-only copy; assign the whole array to change it.)";
    return s;
  }

  template <class M>
  void operator()(const fl::Field<T, M>& f) {
    using E = M;
    const std::string cn = cname, name = f.name;
    M T::*member = f.member;
    const fl::Rule rule = f.rule;
    py::object def;
    py::object shape = py::none();
    std::string type, kind, hint;
    if constexpr (std::is_enum_v<M>) {
      def = py::str(enum_name(defaults.*member));
      type = py::str(bound_type<E>().attr("__name__"));
      kind = "enumeration";
      hint = type;
    } else {
      if constexpr (is_array_v<M>) def = to_python(defaults.*member);
      else def = py::cast(defaults.*member);
      hint = hint_of<M>();
      if constexpr (fl::is_per_joint<M>::value) {
        def = def.attr("tolist")();
        shape = py::make_tuple(int(M::RowsAtCompileTime));
        type = "ndarray";
        kind = "per_joint";
      } else if constexpr (fl::is_eigen<M>::value) {
        def = def.attr("tolist")();
        constexpr int rows = M::RowsAtCompileTime, cols = M::ColsAtCompileTime;
        if constexpr (cols == 1) shape = py::make_tuple(rows);
        else shape = py::make_tuple(rows, cols);
        type = "ndarray";
        kind = M::ColsAtCompileTime == 1 ? "vector" : "matrix";
      } else {
        type = hint;
        kind = std::is_same_v<M, double> ? "real" : (std::is_same_v<M, int> ? "int" : "bool");
      }
    }
    if (kind == "enumeration") kind = "enum";
    const std::string doc = docstring(f.doc, f.unit, f.rule.text, std::string(py::repr(def)),
                                      f.equation, is_array_v<M>);
    py::dict d = entry(f.name, "", type, def, shape, f.unit, f.doc, f.equation);
    d["kind"] = kind;
    if constexpr (!std::is_same_v<M, bool> && !std::is_enum_v<M>) {
      d["rule"] = f.rule.text;
      if (rule.min_sibling != nullptr) d["min"] = rule.min_sibling;
      else if (rule.has_min) d["min"] = rule.min;
      if (rule.has_max) d["max"] = rule.max;
      d["min_inclusive"] = rule.min_sibling != nullptr || (rule.has_min && rule.min_inclusive);
      d["max_inclusive"] = rule.has_max && rule.max_inclusive;
      d["allow_inf"] = rule.allow_inf;
    } else if constexpr (std::is_enum_v<M>) {
      d["rule"] = f.rule.text;
      py::list choices;
      for (const char* n : enum_list(E{}).names) choices.append(n);
      d["choices"] = choices;
    } else {
      d["rule"] = f.rule.text;
    }
    described.append(d);
    info.push_back({name, hint});

    if constexpr (std::is_enum_v<M>) {
      cls.def_property(
          f.name, [member](const T& s) { return s.*member; },
          [member, cn, name, type](T& s, Obj<E> v) {
            check_not_busy(&s, cn.c_str());
            if (!py::isinstance<E>(v)) {
              throw py::type_error(cn + "." + name + ": expected an " + type + " (e.g. " + type +
                                   "." + enum_list(E{}).names[0] + "), got " + type_name(v));
            }
            T copy = s;
            copy.*member = py::cast<E>(v);
            after_set(copy, name.c_str());
            check_or_throw(copy, cn);
            s = copy;
          },
          doc.c_str());
    } else {
      cls.def_property(
          f.name, [member](const T& s) { return to_python(s.*member); },
          [member, cn, name, rule](T& s, ArgOf<M> v) {
            check_not_busy(&s, cn.c_str());
            T copy = s;
            copy.*member = from_python<M>(v, cn + "." + name, rule);
            after_set(copy, name.c_str());
            check_or_throw(copy, cn);
            s = copy;
          },
          doc.c_str());
    }
  }

  /// A nested struct (or the network): a live view (reference_internal) and a whole-object
  /// setter that checks its type and validates the parent.
  template <class Sub>
  void nested(const char* fname, Sub T::*member, const char* fdoc, const char* equation) {
    const std::string cn = cname, name = fname;
    const std::string type = py::str(bound_type<Sub>().attr("__name__"));
    described.append(entry(fname, "group", type, py::none(), py::none(), "", fdoc, equation));
    info.push_back({name, type});
    cls.def_property(
        fname,
        py::cpp_function([member](T& v) -> Sub& { return v.*member; },
                         py::return_value_policy::reference_internal),
        [member, cn, name](T& v, Obj<Sub> x) {
          check_not_busy(&v, cn.c_str());
          T copy = v;
          copy.*member = as_bound<Sub>(x, cn + "." + name);
          after_set(copy, name.c_str());
          check_or_throw(copy, cn);
          v = copy;
        },
        docstring(fdoc, "", "", "", equation, false).c_str());
  }
  template <class M>
  void operator()(const fl::Group<T, M>& g) {
    nested<M>(g.name, g.member, g.doc, g.equation);
  }
};

/// The fields of a bound struct by Python class name (for the keyword constructor, __repr__,
/// pickling): filled by bind_fields.
inline std::vector<FieldInfo>& field_info(const std::string& cname) {
  static auto* m = new std::unordered_map<std::string, std::vector<FieldInfo>>();
  return (*m)[cname];
}

/// The keyword constructors' common part: each keyword of `kw` assigned to `value` through its
/// checked setter (a keyword that is not a field of cname: TypeError naming it), with the
/// per-field checks deferred, then the whole object validated (order of keywords irrelevant).
template <class T>
void assign_keywords_and_check(T& value, const std::string& cname, const py::dict& kw) {
  py::object self = py::cast(&value, py::return_value_policy::reference);
  {
    DeferChecks defer;
    for (auto item : kw) {
      const std::string key = py::str(item.first);
      bool known = false;
      for (const FieldInfo& f : field_info(cname)) known = known || f.name == key;
      if (!known) throw py::type_error(cname + ": unknown field '" + key + "'");
      self.attr(key.c_str()) = item.second;
    }
  }
  check_or_throw(value, cname);
}

/// Binds every field of T on cls from T's field list, plus (unless keyword_init is false) the
/// keyword constructor, and always __repr__, pickling, copies and `__fields__`. The
/// constructor takes keywords only, assigns each through its checked setter with the checks
/// deferred, and validates the whole object at the end, so the order of the keywords does not
/// matter (SimSettings(dt=100, duration=1000) is valid).
template <class T>
void bind_fields(py::class_<T>& cls, bool keyword_init = true, const std::string& init_doc = "") {
  const std::string cname = py::str(cls.attr("__name__"));
  FieldBinder<T> b{cls, cname, {}, py::list()};
  T::visit_fields(b);
  field_info(cname) = b.info;
  cls.attr("__fields__") = py::tuple(b.described);

  auto build = [cname](py::dict kw) {
    T value = DefaultOf<T>::make();
    assign_keywords_and_check(value, cname, kw);
    return value;
  };
  if (keyword_init) {
    std::string sig = "__init__(self";
    bool first = true;
    for (const FieldInfo& f : b.info) {
      sig += first ? ", *, " : ", ";
      first = false;
      sig += f.name + ": " + f.hint + " = ...";
    }
    sig += ") -> None\n\n";
    py::options opts;
    opts.disable_function_signatures();
    cls.def(py::init([cname, build](py::args args, py::kwargs kw) {
              if (args.size() > 0) {
                throw py::type_error(cname + ": takes keyword arguments only, e.g. " + cname +
                                     "(" + field_info(cname).front().name + "=...)");
              }
              return build(kw);
            }),
            (sig + (init_doc.empty() ? "Construct with defaults; any field can be given by "
                                       "keyword; the whole object is validated at the end."
                                     : init_doc))
                .c_str());
  }
  cls.def("__repr__", [cname](py::object self) {
    std::string r = cname + "(";
    bool first = true;
    for (const FieldInfo& f : field_info(cname)) {
      if (!first) r += ", ";
      first = false;
      py::object v = self.attr(f.name.c_str());
      if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
      r += f.name + "=" + std::string(py::repr(v));
    }
    return r + ")";
  });
  cls.def(py::pickle(
      [cname](py::object self) {
        py::dict d;
        for (const FieldInfo& f : field_info(cname)) {
          py::object v = self.attr(f.name.c_str());
          if (py::isinstance<py::array>(v)) v = v.attr("copy")();
          d[f.name.c_str()] = v;
        }
        return d;
      },
      [build](py::dict d) { return build(d); }));
  cls.def("__copy__", [](const T& v) { return T(v); });
  cls.def("__deepcopy__", [](const T& v, py::dict) { return T(v); }, py::arg("memo"));
}

}  // namespace armctl_py
