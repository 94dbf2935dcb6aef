// Order statistics and clocks shared by the apps, reports and benchmarks.
#include <gtest/gtest.h>
#include <locus/common/Statistics.h>
#include <locus/common/Timing.h>

#include <deque>
#include <vector>

TEST(Statistics, PercentileIsNearestRankWithoutInterpolation)
{
    const std::vector<double> v = {5, 1, 4, 2, 3};  // sorted: 1 2 3 4 5
    EXPECT_EQ(locus::percentile(v, 0.0), 1);
    EXPECT_EQ(locus::percentile(v, 0.5), 3);
    EXPECT_EQ(locus::percentile(v, 0.6), 3);   // round(0.6 * 4) = round(2.4) = 2
    EXPECT_EQ(locus::percentile(v, 0.65), 4);  // round(2.6) = 3
    EXPECT_EQ(locus::percentile(v, 0.95), 5);  // round(3.8) = 4
    EXPECT_EQ(locus::percentile(v, 1.0), 5);
    const std::vector<double> even = {4, 1, 3, 2};
    EXPECT_EQ(locus::percentile(even, 0.5), 3);  // round(1.5) = 2: the upper middle value
    EXPECT_EQ(locus::percentile(std::deque<double>{2, 9, 7}, 0.5), 7);
    EXPECT_EQ(locus::percentile(std::vector<double>{}, 0.5), 0);
}

TEST(Statistics, MedianAveragesTheTwoMiddleValuesAndMeanIsTheAverage)
{
    EXPECT_EQ(locus::median(std::vector<double>{5, 1, 3}), 3);
    EXPECT_EQ(locus::median(std::vector<double>{4, 1, 3, 2}), 2.5);
    EXPECT_EQ(locus::median(std::vector<double>{}), 0);
    EXPECT_EQ(locus::mean(std::vector<double>{1, 2, 6}), 3);
    EXPECT_EQ(locus::mean(std::vector<double>{}), 0);
}

TEST(Timing, ClocksAdvanceAndThreadCpuCountsOnlyWork)
{
    const auto t0 = locus::MonotonicClock::now();
    const double cpu0 = locus::threadCpuMs();
    volatile double sink = 0;
    while (locus::threadCpuMs() - cpu0 < 20) sink = sink + 1;  // 20 ms of work on this thread
    const double wall = locus::msSince(t0);
    EXPECT_GE(wall, 20.0 * 0.99);
    EXPECT_GE(locus::processCpuMs(), locus::threadCpuMs());
    EXPECT_EQ(locus::msBetween(t0, t0), 0.0);
}
