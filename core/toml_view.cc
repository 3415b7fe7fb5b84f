#include "core/toml_view.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/format.h"

namespace pendubench {

NumberRule NumberRule::Finite() {
  return {"a finite number", [](double v) { return std::isfinite(v); }};
}
NumberRule NumberRule::Positive() {
  return {"a finite number > 0", [](double v) { return std::isfinite(v) && v > 0; }};
}
NumberRule NumberRule::NonNegative() {
  return {"a finite number >= 0", [](double v) { return std::isfinite(v) && v >= 0; }};
}

toml::table ParseTomlFile(const std::string& path, const std::string& what, std::string* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what + " file");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  if (bytes) *bytes = text;
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " +
                     std::string(e.description()));
  }
}

std::string TomlView::Key(std::string_view k) const {
  return path_.empty() ? std::string(k) : path_ + "." + std::string(k);
}

void TomlView::FailAt(const std::string& key, const std::string& what) const {
  throw InputError(source_ + ": " + key + ": " + what);
}

std::string TomlView::Describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string \"" + std::string(n.as_string()->get()) + "\"";
    case toml::node_type::integer: return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point: return "float " + FormatNumber(n.as_floating_point()->get());
    case toml::node_type::boolean: return n.as_boolean()->get() ? "boolean true" : "boolean false";
    case toml::node_type::array: return "an array of " + std::to_string(n.as_array()->size());
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

void TomlView::AllowOnly(const std::vector<std::string>& allowed) const {
  for (const auto& [k, v] : *t_) {
    const std::string_view name = k.str();
    bool known = false;
    for (const auto& a : allowed) known = known || a == name;
    if (!known) Fail(name, "unknown key; allowed: " + Join(allowed));
  }
}

double TomlView::NumberAt(const toml::node& n, const std::string& key, const NumberRule& rule) const {
  double v;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else {
    FailAt(key, "must be " + rule.what + ", got " + Describe(n));
  }
  if (!rule.ok(v)) FailAt(key, "must be " + rule.what + ", got " + FormatNumber(v));
  return v;
}

std::optional<double> TomlView::OptNumber(std::string_view k, const NumberRule& rule) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  return NumberAt(*n, Key(k), rule);
}

double TomlView::Number(std::string_view k, const NumberRule& rule) const {
  if (!Has(k)) Fail(k, "missing; required: " + rule.what);
  return *OptNumber(k, rule);
}

double TomlView::Number(std::string_view k, const NumberRule& rule, double fallback) const {
  return OptNumber(k, rule).value_or(fallback);
}

std::optional<int64_t> TomlView::OptInteger(std::string_view k, int64_t lo, int64_t hi, const std::string& what) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  const std::string rule =
      what.empty() ? "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" : what;
  const auto* i = n->as_integer();
  if (!i) Fail(k, "must be " + rule + ", got " + Describe(*n));
  if (i->get() < lo || i->get() > hi) Fail(k, "must be " + rule + ", got " + std::to_string(i->get()));
  return i->get();
}

std::optional<std::string> TomlView::OptString(std::string_view k) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  if (!n->is_string()) Fail(k, "must be a string, got " + Describe(*n));
  return std::string(n->as_string()->get());
}

std::optional<bool> TomlView::OptBool(std::string_view k) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  if (!n->is_boolean()) Fail(k, "must be true or false, got " + Describe(*n));
  return n->as_boolean()->get();
}

std::optional<std::string> TomlView::OptChoice(std::string_view k, const std::vector<std::string>& choices) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  std::vector<std::string> quoted;
  for (const auto& c : choices) quoted.push_back("\"" + c + "\"");
  const std::string allowed = Join(quoted, " | ");
  if (!n->is_string()) Fail(k, "must be one of " + allowed + ", got " + Describe(*n));
  const std::string s(n->as_string()->get());
  for (const auto& c : choices)
    if (c == s) return s;
  Fail(k, "must be one of " + allowed + ", got \"" + s + "\"");
}

std::string TomlView::Id(std::string_view k, std::string_view charset, const std::string& charset_text) const {
  const auto s = OptString(k);
  if (!s) Fail(k, "missing; required: an id of " + charset_text);
  if (s->empty() || s->find_first_not_of(charset) != std::string::npos)
    Fail(k, "must be a non-empty id of " + charset_text + ", got \"" + *s + "\"");
  return *s;
}

std::vector<double> TomlView::NumbersAt(const toml::node& n, const std::string& key, size_t size,
                                        const std::string& shape, const NumberRule& element) const {
  const auto* a = n.as_array();
  const std::string expect =
      size ? "an array of " + std::to_string(size) + " numbers " + shape : "an array of numbers " + shape;
  if (!a) FailAt(key, "must be " + expect + ", got " + Describe(n));
  if (size && a->size() != size) FailAt(key, "must be " + expect + ", got " + Describe(n));
  std::vector<double> out;
  for (size_t i = 0; i < a->size(); ++i)
    out.push_back(NumberAt(*a->get(i), key + "[" + std::to_string(i) + "]", element));
  return out;
}

std::optional<std::vector<double>> TomlView::OptNumbers(std::string_view k, size_t size, const std::string& shape,
                                                        const NumberRule& element) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  return NumbersAt(*n, Key(k), size, shape, element);
}

std::vector<double> TomlView::Numbers(std::string_view k, size_t size, const std::string& shape,
                                      const NumberRule& element) const {
  if (!Has(k)) Fail(k, "missing; required: an array of " + std::to_string(size) + " numbers " + shape);
  return *OptNumbers(k, size, shape, element);
}

std::pair<double, double> TomlView::IntervalAt(const toml::node& n, const std::string& key, const NumberRule& lower,
                                               bool allow_equal) const {
  const auto v = NumbersAt(n, key, 2, "[lo, hi]", NumberRule::Finite());
  if (!lower.ok(v[0])) FailAt(key + "[0]", "lower bound must be " + lower.what + ", got " + FormatNumber(v[0]));
  if (!(v[0] < v[1] || (allow_equal && v[0] == v[1])))
    FailAt(key, std::string("must have lo ") + (allow_equal ? "<=" : "<") + " hi, got [" + FormatNumber(v[0]) + ", " +
                    FormatNumber(v[1]) + "]");
  return {v[0], v[1]};
}

std::optional<std::pair<double, double>> TomlView::OptInterval(std::string_view k, const NumberRule& lower,
                                                               bool allow_equal) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  return IntervalAt(*n, Key(k), lower, allow_equal);
}

std::optional<TomlView> TomlView::OptTable(std::string_view k) const {
  const toml::node* n = Get(k);
  if (!n) return std::nullopt;
  if (!n->is_table()) Fail(k, "must be a table, got " + Describe(*n));
  return TomlView(*n->as_table(), Key(k), source_);
}

TomlView TomlView::RequiredTable(std::string_view k, const std::string& what) const {
  if (!Has(k)) Fail(k, "missing; required: a table with " + what);
  return *OptTable(k);
}

std::vector<TomlView> TomlView::Tables(std::string_view k) const {
  std::vector<TomlView> out;
  const toml::node* n = Get(k);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) Fail(k, "must be an array of tables ([[" + std::string(k) + "]]), got " + Describe(*n));
  for (size_t i = 0; i < a->size(); ++i) {
    const std::string key = Key(k) + "[" + std::to_string(i) + "]";
    const toml::table* t = a->get(i)->as_table();
    if (!t) FailAt(key, "must be a table, got " + Describe(*a->get(i)));
    out.emplace_back(*t, key, source_);
  }
  return out;
}

}  // namespace pendubench
