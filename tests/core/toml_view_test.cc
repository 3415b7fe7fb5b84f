#include "core/toml_view.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

namespace pendubench {
namespace {

// The message of the InputError `f` throws, or a test failure.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

class TomlViewTest : public ::testing::Test {
 protected:
  TomlView View(const std::string& text) {
    table_ = toml::parse(text);
    return TomlView(table_, "", "f.toml");
  }
  toml::table table_;
};

TEST_F(TomlViewTest, EveryMessageNamesTheFileAndTheDottedKey) {
  const TomlView v = View("[a]\nb = { c = \"x\" }\n[[list]]\nn = 1\n[[list]]\nn = 2.5\n");
  const TomlView c = *v.RequiredTable("a", "b").OptTable("b");
  EXPECT_EQ(ErrorOf([&] { c.Number("c", NumberRule::Positive()); }),
            "f.toml: a.b.c: must be a finite number > 0, got string \"x\"");
  const auto list = v.Tables("list");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].OptInteger("n", 1, 3), 1);
  EXPECT_EQ(ErrorOf([&] { list[1].OptInteger("n", 1, 3); }),
            "f.toml: list[1].n: must be an integer in [1, 3], got float 2.5");
  EXPECT_EQ(ErrorOf([&] { v.AllowOnly({"list"}); }), "f.toml: a: unknown key; allowed: list");
  EXPECT_EQ(ErrorOf([&] { v.RequiredTable("z", "things"); }), "f.toml: z: missing; required: a table with things");
}

TEST_F(TomlViewTest, NumbersIntervalsChoicesAndIds) {
  const TomlView v = View("x = 3\nr = [2, 1]\ne = [1, 1]\nk = \"b\"\nid = \"a b\"\nbig = 9223372036854775807\n");
  EXPECT_EQ(v.Number("x", NumberRule::Finite()), 3.0);  // integers widen
  EXPECT_EQ(v.Number("missing", NumberRule::Finite(), 7.0), 7.0);
  EXPECT_EQ(ErrorOf([&] { v.Number("missing", NumberRule::Finite()); }),
            "f.toml: missing: missing; required: a finite number");
  EXPECT_EQ(ErrorOf([&] { v.OptInterval("r", NumberRule::Finite()); }), "f.toml: r: must have lo < hi, got [2, 1]");
  EXPECT_EQ(v.OptInterval("e", NumberRule::Finite(), true)->second, 1.0);
  EXPECT_EQ(ErrorOf([&] { v.OptInterval("e", NumberRule::Finite()); }), "f.toml: e: must have lo < hi, got [1, 1]");
  EXPECT_EQ(ErrorOf([&] { v.OptChoice("k", {"a", "c"}); }), "f.toml: k: must be one of \"a\" | \"c\", got \"b\"");
  EXPECT_EQ(ErrorOf([&] { v.Id("id", "ab", "a or b"); }), "f.toml: id: must be a non-empty id of a or b, got \"a b\"");
  EXPECT_EQ(ErrorOf([&] { v.OptInteger("big", 0, 100); }),
            "f.toml: big: must be an integer in [0, 100], got 9223372036854775807");
  EXPECT_EQ(ErrorOf([&] { v.Numbers("x", 2, "[p, q]"); }),
            "f.toml: x: must be an array of 2 numbers [p, q], got integer 3");
}

TEST(ParseTomlFile, SyntaxErrorsCarryLineAndColumn) {
  const auto path = std::filesystem::temp_directory_path() / ("toml_view_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << "a = 1\nb = = 2\n";
  const std::string m = ErrorOf([&] { ParseTomlFile(path.string(), "case"); });
  EXPECT_EQ(m.rfind(path.string() + ":2:", 0), 0u) << m;
  std::filesystem::remove(path);
  EXPECT_EQ(ErrorOf([&] { ParseTomlFile(path.string(), "suite"); }), path.string() + ": cannot open the suite file");
}

}  // namespace
}  // namespace pendubench
