#include <gtest/gtest.h>
#include <locus/eval/Evaluate.h>

#include <regex>
#include <sstream>

#include "eval_test_util.h"

using locus::test::pose;

namespace
{
locus::EvalResult sample()
{
    const locus::Trajectory gt{pose(0, {0, 0, 0}), pose(1, {1, 0, 0}), pose(2, {2, 0, 0})};
    const locus::Trajectory est{pose(0, {0, 0, 0}), pose(1, {1, 0.1, 0}), pose(2, {2, -0.2, 0})};
    locus::EvalOptions o;
    o.segmentLengths = {1, 2, 7};
    return locus::evaluate(gt, est, o);
}

/// The number following "key": in the JSON text (first occurrence), NaN if absent.
double jsonNumber(const std::string& json, const std::string& key)
{
    std::smatch m;
    const std::regex re("\"" + key + "\": (-?[0-9.]+(?:[eE][-+]?[0-9]+)?)");
    if (!std::regex_search(json, m, re)) return std::nan("");
    return std::stod(m[1].str());
}
}  // namespace

TEST(EvalReport, JsonParsesBack)
{
    const auto r = sample();
    const std::string js = locus::toJson(r);
    // Numbers are written with enough digits to read back bit-exactly.
    EXPECT_EQ(jsonNumber(js, "rmse"), r.ape.transRmse) << js;
    EXPECT_EQ(jsonNumber(js, "max"), r.ape.transMax);
    EXPECT_EQ(jsonNumber(js, "matched"), 3.0);
    EXPECT_EQ(jsonNumber(js, "translation_percent"), r.relative[0].transPercent);
    EXPECT_NEAR(r.ape.transRmse, std::sqrt((0.01 + 0.04) / 3), 1e-15);
    EXPECT_TRUE(std::regex_search(js, std::regex("\"mode\": \"origin\"")));
    EXPECT_TRUE(std::regex_search(js, std::regex("\"skipped_lengths_m\": \\[7\\]")));
    // Balanced braces/brackets and no NaN tokens.
    int depth = 0;
    for (char c : js)
    {
        if (c == '{' || c == '[') depth++;
        if (c == '}' || c == ']') depth--;
        EXPECT_GE(depth, 0);
    }
    EXPECT_EQ(depth, 0);
    EXPECT_EQ(js.find("nan"), std::string::npos);
    EXPECT_EQ(js.find("inf"), std::string::npos);
}

TEST(EvalReport, TablePrintsMatchedCountAndNumbers)
{
    const auto r = sample();
    std::ostringstream os;
    locus::printTable(os, r);
    const std::string t = os.str();
    EXPECT_NE(t.find("matched poses     : 3"), std::string::npos) << t;
    char rmse[32];
    std::snprintf(rmse, sizeof(rmse), "rmse %.6f", r.ape.transRmse);
    EXPECT_NE(t.find(rmse), std::string::npos) << t;
    EXPECT_NE(t.find("skipped"), std::string::npos) << t;
}
