// Duplicated keys in YAML text: parseYamlText rejects them naming the key path and both lines
// (MRPT's own loader keeps one of two equal keys silently; libfyaml alone names neither).
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "locus_test_data.h"

namespace
{
/// The error of parsing `text` ("" if accepted).
std::string dupError(const std::string& text)
{
    try
    {
        locus::parseYamlText(text, "p.yaml");
    }
    catch (const locus::Error& e)
    {
        return e.what();
    }
    return "";
}

/// The message for `key` first on line `first`, again at line `again`, column `column`.
std::string expected(const std::string& key, int first, int again, int column)
{
    return "p.yaml:" + std::to_string(again) + ":" + std::to_string(column) + ": key '" + key +
           "': duplicated key (line " + std::to_string(first) + " and again line " +
           std::to_string(again) + ")";
}

std::string readFile(const std::filesystem::path& p)
{
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}
}  // namespace

TEST(YamlDuplicateKeys, SameKeyTwiceAtTheTopLevel)
{
    EXPECT_EQ(dupError("threads: 1\nthreads: 8\n"), expected("threads", 1, 2, 1));
    // Whole sections given twice (MRPT would merge or replace them).
    EXPECT_EQ(dupError("map:\n  window_half_size: 50\nkeyframes:\n  translation: 1\nmap:\n"
                       "  recenter_distance: 25\n"),
              expected("map", 1, 5, 1));
}

TEST(YamlDuplicateKeys, NestedKeyNamesTheFullPathAndBothLines)
{
    const std::string y =
        "threads: 1\n"
        "preprocess:\n"
        "  min_range: 0.3\n"
        "  voxel:\n"
        "    n_desired: 500   # first\n"
        "    gain: 0.5\n"
        "    n_desired: 3000  # second\n";
    EXPECT_EQ(dupError(y), expected("preprocess.voxel.n_desired", 5, 7, 5));
    // A key of the parent mapping repeated after a child mapping closed.
    EXPECT_EQ(dupError("preprocess:\n  min_range: 1\n  voxel:\n    n_desired: 5\n"
                       "  min_range: 2\n"),
              expected("preprocess.min_range", 2, 5, 3));
    // Through parseYamlText, as every loader does: the same message.
    try
    {
        locus::parseYamlText(y, "p.yaml");
        ADD_FAILURE() << "duplicate accepted";
    }
    catch (const locus::Error& e)
    {
        EXPECT_EQ(std::string(e.what()), expected("preprocess.voxel.n_desired", 5, 7, 5));
    }
}

TEST(YamlDuplicateKeys, SameKeyUnderDifferentParentsIsFine)
{
    EXPECT_EQ(dupError("scan_to_scan:\n  max_iterations: 20\nscan_to_map:\n  max_iterations: 20\n"),
              "");
    EXPECT_EQ(dupError("a:\n  v:\n    x: 1\n  w:\n    x: 2\nb:\n  v:\n    x: 3\n"), "");
    EXPECT_EQ(dupError("a:\n  a:\n    a: 1\n"), "");  // a key equal to its parent's
    EXPECT_EQ(dupError("A: 1\na: 2\n"), "");          // keys are case sensitive
    // ... but the check still works deeper after such siblings.
    EXPECT_EQ(dupError("a:\n  v:\n    x: 1\n  w:\n    x: 2\n    x: 3\n"),
              expected("a.w.x", 5, 6, 5));
}

TEST(YamlDuplicateKeys, ListItemsWithTheSameKeysAreFine)
{
    // Every "- " item is a new mapping, indented or not under its key.
    EXPECT_EQ(dupError("sensors:\n  - label: a\n    topic: t\n  - label: b\n    topic: u\n"), "");
    EXPECT_EQ(dupError("sensors:\n- label: a\n  topic: t\n- label: b\n  topic: u\nother: 1\n"), "");
    EXPECT_EQ(dupError("sensors:\n  -\n    label: a\n  -\n    label: b\n"), "");
    EXPECT_EQ(dupError("- x: 1\n- x: 2\n"), "");
    // Inside one item a duplicate is still one, named by its item index.
    EXPECT_EQ(dupError("sensors:\n  - label: a\n  - label: b\n    topic: t\n    label: c\n"),
              expected("sensors[1].label", 3, 5, 5));
    // A key after the list, at the level of the list's key, belongs to the outer mapping.
    EXPECT_EQ(dupError("sensors:\n- label: a\n- label: b\nsensors: 2\n"),
              expected("sensors", 1, 4, 1));
}

TEST(YamlDuplicateKeys, CommentsAndQuotedTextAreIgnored)
{
    EXPECT_EQ(dupError("# threads: 1\nthreads: 2   # threads: 3\n  # threads: 4\n"), "");
    EXPECT_EQ(dupError("a: 'a: 1 # a: 2'\nb: \"b: c\"\nc: x#not a comment\nd: [a, a] # a: 1\n"),
              "");
    // A quoted key is the same key as its plain spelling.
    EXPECT_EQ(dupError("\"a\": 1\n'b': 2\na: 3\n"), expected("a", 1, 3, 1));
    // Multi-line quoted scalar.
    EXPECT_EQ(dupError("a: \"first\n  a: still the string\"\nb: 1\n"), "");
}

TEST(YamlDuplicateKeys, BlockScalarsAreIgnored)
{
    EXPECT_EQ(dupError("text: |\n  a: 1\n  a: 2\n\n  a: 3\nb: 1\n"), "");
    EXPECT_EQ(dupError("- |\n  a: 1\n  a: 2\n- b: 1\n"), "");
    EXPECT_EQ(dupError("text: >-\n  x: 1\ntext: 2\n"), expected("text", 1, 3, 1));
}

TEST(YamlDuplicateKeys, FlowCollections)
{
    // Flow sequences hold no keys; separate flow mappings are separate.
    EXPECT_EQ(dupError("a: [1, 1, {x: 1}, {x: 2}]\nb: {x: 1, y: [x, x]}\n"), "");
    // A duplicate inside a flow mapping, also over several lines.
    EXPECT_EQ(dupError("preprocess: {min_range: 1, voxel: {n_desired: 1, n_desired: 2}}\n"),
              expected("preprocess.voxel.n_desired", 1, 1, 50));
    EXPECT_EQ(dupError("a: {x: 1,\n    \"x\": 2}\n"), expected("a.x", 1, 2, 5));
    // The block mapping continues after a multi-line flow value.
    EXPECT_EQ(dupError("a: [1,\n  2]\nb: 1\na: 3\n"), expected("a", 1, 4, 1));
}

TEST(YamlDuplicateKeys, DocumentsLineEndingsAndMalformedText)
{
    // A second document is not a place for the same key again: it is an error of its own (MRPT's
    // loader read the first document and dropped the rest).
    EXPECT_EQ(dupError("a: 1\n---\na: 2\n"),
              "p.yaml:2:1: malformed YAML: a second document ('---'): a parameter file holds one");
    EXPECT_EQ(dupError("---\na: 1\n...\n"), "");  // one document, explicitly delimited
    EXPECT_EQ(dupError("a: 1\r\nb: 2\r\na: 3\r\n"), expected("a", 1, 3, 1));
    EXPECT_EQ(dupError("\xEF\xBB\xBF"
                       "a: 1\na: 2\n"),
              expected("a", 1, 2, 1));
    // Syntax errors are errors (libyaml's message, at its line and column), not duplicates.
    for (const std::string bad :
         {"a: [1, 2\nc: 3\n", "a: {b: 1\n", "a: 'x\n", "{", "]]]", "\"", "a: 1\n b: 2\n"})
    {
        const std::string e = dupError(bad);
        EXPECT_EQ(e.rfind("p.yaml:", 0), 0u) << bad << " -> " << e;
        EXPECT_NE(e.find(": malformed YAML: "), std::string::npos) << bad << " -> " << e;
        EXPECT_EQ(e.find("duplicated"), std::string::npos) << bad << " -> " << e;
    }
    // Valid YAML that no parameter file can mean: empty keys, a key without any value.
    EXPECT_EQ(dupError("- - - ? \n      : 1\n"),
              "p.yaml:1:8: key '[0][0][0]': a mapping key is empty");
    EXPECT_EQ(dupError("? \n: 1\n"), "p.yaml:1:2: key '<top>': a mapping key is empty");
    // YAML 1.1 (libyaml) has no implicit empty key: ":" alone is a syntax error.
    EXPECT_EQ(dupError(":\n"),
              "p.yaml:1:1: malformed YAML: did not find expected key (while "
              "parsing a block mapping that starts at 1:1)");
    EXPECT_EQ(dupError("a: |"), "");        // an empty block scalar is the empty text
    EXPECT_EQ(dupError("? x\n: y\n"), "");  // an explicit key
}

TEST(YamlDuplicateKeys, EveryYamlFileOfTheRepositoryPasses)
{
    namespace fs = std::filesystem;
    std::size_t n = 0;
    for (const char* dir : {"params", "rawlog_tools", "tests/fuzz/corpus/params"})
        for (const auto& e : fs::recursive_directory_iterator(locus::test::sourcePath(dir)))
        {
            const auto ext = e.path().extension();
            if (!e.is_regular_file() || (ext != ".yaml" && ext != ".yml")) continue;
            EXPECT_EQ(dupError(readFile(e.path())), "") << e.path();
            n++;
        }
    EXPECT_GE(n, 10u);  // 4 params, 2 bag2rawlog configs, 4 fuzz seeds
}

TEST(YamlDuplicateKeys, ArbitraryBytesNeverCrash)
{
    // Prefixes and byte flips of a real file: the parser accepts or throws one line of
    // locus::Error naming the file (nothing else, no crash).
    const std::string base = readFile(locus::test::sourcePath("params/default.yaml"));
    ASSERT_GT(base.size(), 1000u);
    std::size_t accepted = 0;
    for (std::size_t len = 0; len <= base.size(); len += 7) try
        {
            locus::parseYamlText(base.substr(0, len), "p.yaml");
            accepted++;
        }
        catch (const locus::Error& e)
        {
            // No prefix of a duplicate-free file has a duplicate (a prefix may end in a key
            // without its value, or inside a flow collection).
            EXPECT_EQ(std::string(e.what()).find("duplicated"), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).rfind("p.yaml", 0), 0u) << e.what();
        }
    EXPECT_GT(accepted, 10u);
    unsigned seed = 12345;
    const std::string flips = "\n:#-[]{}'\" |>\t";
    for (int i = 0; i < 3000; i++)
    {
        std::string s = base;
        for (int k = 0; k < 4; k++)
        {
            seed = seed * 1103515245u + 12345u;
            const std::size_t at = (seed >> 8) % s.size();
            seed = seed * 1103515245u + 12345u;
            s[at] = flips[(seed >> 8) % flips.size()];
        }
        try
        {
            locus::parseYamlText(s, "p.yaml");
        }
        catch (const locus::Error& e)
        {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind("p.yaml", 0), 0u) << m;
            EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        }
    }
}
