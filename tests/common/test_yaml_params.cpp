#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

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

TEST(YamlParams, SyntaxErrorsNameLineAndColumn)
{
    // libfyaml's message at its position (1-based line and column).
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"threads: 1\n  bad indent: [\n",
         "t.yaml:2:13: malformed YAML: mapping values are not allowed in this context"},
        {"a: 'x\n",
         "t.yaml:2:1: malformed YAML: found unexpected end of stream (while scanning a quoted "
         "scalar that starts at 1:4)"},
        {"a: 1\nb: \"x\n",
         "t.yaml:3:1: malformed YAML: found unexpected end of stream (while scanning a quoted "
         "scalar that starts at 2:4)"},
        {"a: 1\nb: 2\nc: x: 1\n",
         "t.yaml:3:5: malformed YAML: mapping values are not allowed in this context"},
        {"a: [1]]\n",
         "t.yaml:1:7: malformed YAML: did not find expected key (while parsing a block mapping "
         "that starts at 1:1)"},
        {"a: 1\nb: \xb1"
         "1\n",
         "t.yaml:2:4: malformed YAML: invalid UTF-8"},
        {"a: \xc3\xa9t\xc3\xa9\nb: x\xe2\x82\n", "t.yaml:2:5: malformed YAML: invalid UTF-8"},
        {std::string("a: \x01\x02\xff\xfe\n"), "t.yaml:1:6: malformed YAML: invalid UTF-8"},
        // Surrogate, above U+10FFFF, overlong: libfyaml 0.7.12 hung on the first two after '%'.
        {"a: 1\n%x\xed\xa0\x80\n", "t.yaml:2:3: malformed YAML: invalid UTF-8"},
        {"%x\xf4\x90\x80\x80\n", "t.yaml:1:3: malformed YAML: invalid UTF-8"},
        {"a: \xe0\x9f\xbf\n", "t.yaml:1:4: malformed YAML: invalid UTF-8"},
        {"a: \xf0\x8f\xbf\xbf\n", "t.yaml:1:4: malformed YAML: invalid UTF-8"},
        // Well-formed UTF-8 that YAML does not allow, at its character's line and column.
        {"a: 1\nb: \xc3\xa9\x01\n",
         "t.yaml:2:5: malformed YAML: control characters are not allowed"},
        {"a: \xc2\x80\n", "t.yaml:1:4: malformed YAML: control characters are not allowed"},
        {std::string(100, '[') + std::string(100, ']'),
         "t.yaml:1:65: malformed YAML: nested deeper than 64 levels"},
    };
    for (const auto& [text, message] : cases)
        EXPECT_EQ(errorOf([&] { locus::parseYamlText(text, "t.yaml"); }), message) << text;
}

TEST(YamlParams, WellFormedUtf8AtTheEdgesOfEachRangeIsAccepted)
{
    // U+00A0, U+07FF, U+0800, U+D7FF, U+E000, U+FFFD, U+10000, U+10FFFF (U+0080..U+009F, U+FFFE and
    // U+FFFF are not printable YAML characters: the next test).
    const std::string edges =
        "\xc2\xa0\xdf\xbf\xe0\xa0\x80\xed\x9f\xbf\xee\x80\x80"
        "\xef\xbf\xbd\xf0\x90\x80\x80\xf4\x8f\xbf\xbf";
    auto s = sec("a: '" + edges + "'\n");
    EXPECT_EQ(s.getString("a", ""), edges);
    EXPECT_NO_THROW(s.finish());
}

TEST(YamlParams, ScalarsNullsAndEmptyValues)
{
    auto s = sec("a: ~\nb: null\nc: 'null'\nd: \"~\"\ne: ''\nf: |\n  two\n  lines\n");
    EXPECT_DOUBLE_EQ(s.getDouble("a", 2.5, 0, 10), 2.5);  // null: the default
    EXPECT_EQ(s.getString("b", "dflt"), "dflt");
    EXPECT_EQ(s.getString("c", "dflt"), "null");  // quoted: the text
    EXPECT_EQ(s.getString("d", "dflt"), "~");
    EXPECT_EQ(s.getString("e", "dflt"), "");
    EXPECT_EQ(s.getString("f", ""), "two\nlines");
    EXPECT_NO_THROW(s.finish());
    // A key without any value is a forgotten value, not a default.
    EXPECT_EQ(errorOf([] { sec("a: 1\nsub:\n  n_desired:\n  k: 2\n"); }),
              "t.yaml:3:3: key 'sub.n_desired': no value (write ~ for the default)");
    EXPECT_EQ(errorOf([] { sec("a: {b: }\n"); }),
              "t.yaml:1:5: key 'a.b': no value (write ~ for the default)");
    // Anchors and aliases, and non-scalar keys, have no use in parameter files.
    EXPECT_EQ(errorOf([] { sec("a: &x 5\nb: *x\n"); }),
              "t.yaml:2:4: key 'b': aliases (*name) are not supported in parameter files");
    EXPECT_EQ(errorOf([] { sec("m:\n  ? [1, 2]\n  : 3\n"); }),
              "t.yaml:2:5: key 'm': a mapping key must be a scalar, not a sequence");
}

TEST(YamlParams, ParsingLeavesStderrAlone)
{
    // MRPT's loader printed libfyaml's errors on stderr; the old work-around pointed fd 2 at a
    // temporary file during each parse, so what another thread wrote to stderr meanwhile was lost.
    // Here one thread writes numbered lines to fd 2 (a file) while this one parses broken texts:
    // the file must hold exactly those lines.
    std::fflush(stderr);
    FILE* capture = std::tmpfile();
    ASSERT_NE(capture, nullptr);
    const int savedErr = dup(2);
    ASSERT_GE(savedErr, 0);
    ASSERT_EQ(dup2(fileno(capture), 2), 2);
    constexpr int kLines = 1000;
    std::atomic<bool> writing{true};
    std::thread writer(
        [&]
        {
            for (int i = 0; i < kLines; i++)
            {
                const std::string line = "line " + std::to_string(i) + "\n";
                if (write(2, line.data(), line.size()) != static_cast<ssize_t>(line.size())) break;
                std::this_thread::yield();
            }
            writing = false;
        });
    std::size_t parses = 0, namedErrors = 0;
    for (int round = 0; round < 100 || writing.load(); round++)
        for (const char* bad : {"a: [1, 2\n", "a: 1\na: 2\n", "{{{{\n", "a: 'x\n"})
        {
            const std::string e = errorOf([&] { locus::parseYamlText(bad, "bad.yaml"); });
            parses++;
            if (e.rfind("bad.yaml:", 0) == 0) namedErrors++;
        }
    writer.join();
    std::fflush(stderr);
    dup2(savedErr, 2);
    close(savedErr);

    std::string expected;
    for (int i = 0; i < kLines; i++) expected += "line " + std::to_string(i) + "\n";
    std::string got;
    std::rewind(capture);
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof(buf), capture)) > 0;) got.append(buf, n);
    std::fclose(capture);
    const auto diff = std::mismatch(got.begin(), got.end(), expected.begin(), expected.end());
    EXPECT_TRUE(got == expected) << "fd 2 holds " << got.size() << " bytes, " << expected.size()
                                 << " written; first difference at byte "
                                 << (diff.first - got.begin()) << ": '"
                                 << got.substr(diff.first - got.begin(), 60) << "'";
    EXPECT_EQ(namedErrors, parses);
}

TEST(YamlParams, TwoThreadsParseAtTheSameTime)
{
    // Each thread parses good and bad texts over and over; every result equals the one-thread one.
    const std::vector<std::string> texts = {"a: 0.25\nb: {c: [1, 2, {d: x}], e: true}\n",
                                            "a: [1, 2\n",
                                            "a: 1\nb: 2\na: 3\n",
                                            "x:\n  y: 1\n  y: 2\n",
                                            "a: 'x\n",
                                            "m: {k: v}\n"};
    const auto resultOf = [](const std::string& text)
    {
        try
        {
            auto y = locus::parseYamlText(text, "t.yaml");
            return std::string("ok ") + std::to_string(y.asMap().size());
        }
        catch (const locus::Error& e)
        {
            return std::string(e.what());
        }
    };
    std::vector<std::string> expected;
    for (const auto& t : texts) expected.push_back(resultOf(t));
    EXPECT_EQ(expected[0], "ok 2");
    EXPECT_EQ(expected[2], "t.yaml:3:1: key 'a': duplicated key (line 1 and again line 3)");
    std::atomic<int> mismatches{0};
    const auto work = [&]
    {
        for (int i = 0; i < 400; i++)
            for (std::size_t k = 0; k < texts.size(); k++)
                if (resultOf(texts[k]) != expected[k]) mismatches++;
    };
    std::thread a(work), b(work);
    a.join();
    b.join();
    EXPECT_EQ(mismatches.load(), 0);
}

TEST(YamlParams, MessagesStayOnOneLineForKeysAndValuesWithControlCharacters)
{
    // A plain key folded over lines inside a flow map (found by fuzz_params), an escaped newline
    // in a quoted value and a tab in a key: every message is one line, with the characters escaped.
    const auto folded = errorOf([] { sec("m: {ke\n\n y, z: 1}\n"); });
    ASSERT_FALSE(folded.empty());
    EXPECT_EQ(folded.find('\n'), std::string::npos) << folded;
    EXPECT_EQ(folded.rfind("t.yaml", 0), 0u) << folded;

    auto s = sec("n: \"1\\n2\"\n\"a\\tb\": 3\n");
    const auto value = errorOf([&] { s.getDouble("n", 0, 0, 10); });
    EXPECT_NE(value.find("got '1\\n2'"), std::string::npos) << value;
    const auto key = errorOf([&] { s.finish(); });
    EXPECT_NE(key.find("key 'a\\tb'"), std::string::npos) << key;
    EXPECT_EQ(key.find('\t'), std::string::npos) << key;
}
