// A validating, read-only view of one TOML table at a dotted key path. Case files (core/case.cc),
// suite files (experiments/suite/suite.cc) and solution files read through it, so every refusal has
// one wording:
//
//   FILE: dotted.key: what is wrong; allowed: ...      (unknown keys)
//   FILE: dotted.key: must be RULE, got VALUE           (a value of the wrong kind or range)
//   FILE: dotted.key: missing; required: ...            (a required key)
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>  // Debian ships the split headers, not the single toml.hpp

namespace pendubench {

// Bad input in a file: the message starts with "FILE: " and says what is allowed.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A number's constraint and the phrase messages use for it ("a finite number > 0").
struct NumberRule {
  std::string what;
  std::function<bool(double)> ok;

  static NumberRule Finite();
  static NumberRule Positive();     // finite, > 0
  static NumberRule NonNegative();  // finite, >= 0
};

// Reads and parses a TOML file; a syntax error becomes "FILE:LINE:COLUMN: description" and a missing
// file "FILE: cannot open the WHAT file". `bytes`, if given, receives the file's content.
toml::table ParseTomlFile(const std::string& path, const std::string& what, std::string* bytes = nullptr);

class TomlView {
 public:
  // `path` is the dotted key of `table` ("" for the root); `source` names the file in messages.
  TomlView(const toml::table& table, std::string path, std::string source)
      : t_(&table), path_(std::move(path)), source_(std::move(source)) {}

  std::string Key(std::string_view k) const;
  [[noreturn]] void Fail(std::string_view k, const std::string& what) const { FailAt(Key(k), what); }
  [[noreturn]] void FailAt(const std::string& key, const std::string& what) const;
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  bool Has(std::string_view k) const { return t_->get(k) != nullptr; }
  const toml::node* Get(std::string_view k) const { return t_->get(k); }
  const toml::table& raw() const { return *t_; }

  // Every key present must be one of `allowed`.
  void AllowOnly(const std::vector<std::string>& allowed) const;

  // Numbers: integers widen to double; a string or a table is refused with what it was.
  double NumberAt(const toml::node& n, const std::string& key, const NumberRule& rule) const;
  std::optional<double> OptNumber(std::string_view k, const NumberRule& rule) const;
  double Number(std::string_view k, const NumberRule& rule) const;  // required
  double Number(std::string_view k, const NumberRule& rule, double fallback) const;

  // An integer in [lo, hi]; a float is refused. `what` defaults to "an integer in [lo, hi]".
  std::optional<int64_t> OptInteger(std::string_view k, int64_t lo, int64_t hi, const std::string& what = "") const;

  std::optional<std::string> OptString(std::string_view k) const;
  // true or false; anything else is refused with what it was.
  std::optional<bool> OptBool(std::string_view k) const;
  // A string that must be one of `choices`.
  std::optional<std::string> OptChoice(std::string_view k, const std::vector<std::string>& choices) const;
  // A required id: non-empty, only characters of `charset` (described as `charset_text`).
  std::string Id(std::string_view k, std::string_view charset, const std::string& charset_text) const;

  // An array of numbers; `size` 0 accepts any length. `shape` describes it ("[q1, q2] in rad").
  std::vector<double> NumbersAt(const toml::node& n, const std::string& key, size_t size, const std::string& shape,
                                const NumberRule& element) const;
  std::optional<std::vector<double>> OptNumbers(std::string_view k, size_t size, const std::string& shape,
                                                const NumberRule& element = NumberRule::Finite()) const;
  std::vector<double> Numbers(std::string_view k, size_t size, const std::string& shape,
                              const NumberRule& element = NumberRule::Finite()) const;

  // [lo, hi], both finite, lo checked against `lower`; lo < hi, or lo <= hi when `allow_equal`.
  std::pair<double, double> IntervalAt(const toml::node& n, const std::string& key, const NumberRule& lower,
                                       bool allow_equal = false) const;
  std::optional<std::pair<double, double>> OptInterval(std::string_view k, const NumberRule& lower,
                                                       bool allow_equal = false) const;

  std::optional<TomlView> OptTable(std::string_view k) const;
  TomlView RequiredTable(std::string_view k, const std::string& what) const;
  // [[k]]: an array of tables, each as a view named k[i]; absent: none.
  std::vector<TomlView> Tables(std::string_view k) const;

  // "got ..." text for a node: "string \"x\"", "integer 3", "float 0.5", "an array of 2", ...
  static std::string Describe(const toml::node& n);

 private:
  const toml::table* t_;
  std::string path_;
  std::string source_;
};

}  // namespace pendubench
