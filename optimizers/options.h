// Optimizer options: each backend keeps a plain struct with defaults (the Ceres Solver::Options
// style) and lists its fields once, with a one-line description, in an OptionFields table. The
// table gives parsing from `--set key=value` and TOML, validation errors naming the option, and
// the listing `pendubench optimizers` prints.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace pendubench {

// Raw option values by name, as text ("40", "1e-8", "true", "clamp").
using OptionMap = std::map<std::string, std::string>;

class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// One documented option, for listings.
struct OptionDoc {
  std::string name, type, default_value, help;
};

template <class O>
class OptionFields {
 public:
  using Member = std::variant<int O::*, long O::*, double O::*, bool O::*, std::string O::*>;
  struct Field {
    std::string name, help;
    Member member;
    std::vector<std::string> choices;  // strings only: the allowed values (empty: any)
  };

  OptionFields& Add(std::string name, Member m, std::string help, std::vector<std::string> choices = {}) {
    fields_.push_back({std::move(name), std::move(help), m, std::move(choices)});
    return *this;
  }

  // Sets each named field from its text; unknown names and unparsable values throw OptionError
  // naming the option and what is allowed. `who` prefixes messages (the optimizer's name).
  void Apply(const std::string& who, const OptionMap& values, O* o) const {
    for (const auto& [key, text] : values) {
      const Field* f = Find(key);
      if (!f) {
        std::string known;
        for (const Field& g : fields_) known += (known.empty() ? "" : ", ") + g.name;
        throw OptionError(who + ": unknown option '" + key + "'; allowed: " + (known.empty() ? "(none)" : known));
      }
      const std::string& value = text;  // clang 14 cannot capture a structured binding in a lambda
      std::visit([&](auto m) { Parse(who, *f, value, &(o->*m)); }, f->member);
    }
  }

  std::vector<OptionDoc> Describe(const O& defaults) const {
    std::vector<OptionDoc> docs;
    for (const Field& f : fields_) {
      OptionDoc d{f.name, "", "", f.help};
      std::visit(
          [&](auto m) {
            using V = std::decay_t<decltype(defaults.*m)>;
            d.type = TypeName<V>();
            d.default_value = ToText(defaults.*m);
          },
          f.member);
      if (!f.choices.empty()) {
        d.type += " {";
        for (size_t i = 0; i < f.choices.size(); ++i) d.type += (i ? "|" : "") + f.choices[i];
        d.type += "}";
      }
      docs.push_back(d);
    }
    return docs;
  }

 private:
  const Field* Find(const std::string& name) const {
    for (const Field& f : fields_)
      if (f.name == name) return &f;
    return nullptr;
  }
  template <class V>
  static std::string TypeName() {
    if constexpr (std::is_same_v<V, bool>)
      return "bool";
    else if constexpr (std::is_integral_v<V>)
      return "int";
    else if constexpr (std::is_floating_point_v<V>)
      return "float";
    else
      return "string";
  }
  template <class V>
  static std::string ToText(const V& v) {
    if constexpr (std::is_same_v<V, bool>)
      return v ? "true" : "false";
    else if constexpr (std::is_same_v<V, std::string>)
      return v;
    else {
      std::ostringstream s;
      s << v;
      return s.str();
    }
  }
  template <class V>
  static void Parse(const std::string& who, const Field& f, const std::string& text, V* out) {
    auto fail = [&](const std::string& allowed) {
      throw OptionError(who + ": option '" + f.name + "' = '" + text + "': expected " + allowed);
    };
    if constexpr (std::is_same_v<V, bool>) {
      if (text == "true" || text == "1")
        *out = true;
      else if (text == "false" || text == "0")
        *out = false;
      else
        fail("true or false");
    } else if constexpr (std::is_same_v<V, std::string>) {
      if (!f.choices.empty()) {
        bool ok = false;
        std::string list;
        for (const auto& c : f.choices) {
          ok = ok || c == text;
          list += (list.empty() ? "" : ", ") + c;
        }
        if (!ok) fail("one of " + list);
      }
      *out = text;
    } else if constexpr (std::is_integral_v<V>) {
      size_t used = 0;
      long long v = 0;
      bool in_range = true;
      try {
        v = std::stoll(text, &used);
      } catch (const std::out_of_range&) {
        in_range = false;
      } catch (const std::invalid_argument&) {
        used = 0;
      }
      // No silent wrap-around: 4294967298 is not a swarm of 2.
      in_range = in_range && v >= std::numeric_limits<V>::min() && v <= std::numeric_limits<V>::max();
      if (in_range && (used == 0 || used != text.size())) fail("an integer");
      if (!in_range)
        fail("an integer in [" + std::to_string(std::numeric_limits<V>::min()) + ", " +
             std::to_string(std::numeric_limits<V>::max()) + "]");
      *out = static_cast<V>(v);
    } else {
      size_t used = 0;
      try {
        *out = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) fail("a number");
      if (!std::isfinite(*out)) fail("a finite number");
    }
  }

  std::vector<Field> fields_;
};

// The largest population or swarm any optimizer accepts: its memory and one generation's cost grow
// with the size, and a typo must not end in std::bad_alloc.
inline constexpr int kMaxPopulation = 100000;

// Validation helpers for IsValid-style checks: they throw OptionError naming the option.
inline void Require(bool ok, const std::string& who, const std::string& option, const std::string& rule) {
  if (!ok) throw OptionError(who + ": option '" + option + "' " + rule);
}

}  // namespace pendubench
