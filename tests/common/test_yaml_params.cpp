#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

#include <functional>

using locus::YamlSection;

namespace
{
YamlSection sec(const std::string& text)
{
    return YamlSection(locus::parseYamlText(text, "t.yaml"), "t.yaml");
}

std::string errorOf(const std::function<void()>& f)
{
    try
    {
        f();
    }
    catch (const locus::Error& e)
    {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(YamlParams, ReadsTypedValuesAndDefaults)
{
    auto s = sec("a: 0.25\nb: 7\nc: true\nd: gicp\n");
    EXPECT_DOUBLE_EQ(s.getDouble("a", 1.0, 0.0, 1.0), 0.25);
    EXPECT_EQ(s.getInt("b", 0, 0, 10), 7);
    EXPECT_TRUE(s.getBool("c", false));
    EXPECT_EQ(s.getEnum("d", "normal_gicp", {"normal_gicp", "gicp"}), "gicp");
    EXPECT_DOUBLE_EQ(s.getDouble("missing", 3.5, 0, 10), 3.5);
    EXPECT_NO_THROW(s.finish());
}

TEST(YamlParams, IntegerKeyRejectsFraction)
{
    // MRPT's as<int>() would silently truncate 0.25 to 0.
    auto s = sec("n: 0.25\n");
    EXPECT_NE(errorOf([&] { s.getInt("n", 1, 1, 100); }).find("key 'n': expected an integer"),
              std::string::npos);
}

TEST(YamlParams, OutOfRangeNamesKeyAndRange)
{
    auto s = sec("filter: {n_desired: 0}\n");
    auto f = s.section("filter");
    const auto e = errorOf([&] { f.getInt("n_desired", 3000, 100, 1000000); });
    EXPECT_NE(e.find("t.yaml: key 'filter.n_desired'"), std::string::npos) << e;
    EXPECT_NE(e.find("[100, 1000000]"), std::string::npos) << e;
}

TEST(YamlParams, UnknownKeyIsReported)
{
    auto s = sec("good: 1\ntypo_key: 2\n");
    s.getInt("good", 0, 0, 5);
    const auto e = errorOf([&] { s.finish(); });
    EXPECT_NE(e.find("key 'typo_key': unknown key"), std::string::npos) << e;
}

TEST(YamlParams, WrongTypes)
{
    auto s = sec("x: hello\nm: {a: 1}\nb: maybe\n");
    EXPECT_NE(errorOf([&] { s.getDouble("x", 0, 0, 1); }).find("expected a number"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { s.getDouble("m", 0, 0, 1); }).find("expected a scalar"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { s.getBool("b", false); }).find("expected true or false"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { s.section("x"); }).find("expected a map"), std::string::npos);
}

TEST(YamlParams, MalformedYamlIsAnError)
{
    const auto e = errorOf([] { locus::parseYamlText("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"); });
    EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
    EXPECT_NE(errorOf([] { locus::loadYamlFile("/nonexistent/p.yaml"); }).find("cannot open"),
              std::string::npos);
}
