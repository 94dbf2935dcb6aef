#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <mrpt/poses/CPose3D.h>

#include <fstream>

#include "locus_test_data.h"

TEST(Trajectory, TumRoundTrip)
{
    const auto dir = locus::test::scratchDir("tum_roundtrip");
    locus::Trajectory tr;
    for (int i = 0; i < 5; i++)
    {
        locus::StampedPose p;
        p.t = 1630577758.5 + 0.5 * i;
        p.T = Eigen::Translation3d(i, -2.0 * i, 0.1) *
              Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(0.2, 0.3, 1).normalized());
        tr.push_back(p);
    }
    locus::writeTum(dir + "/a.tum", tr);
    const auto back = locus::readTum(dir + "/a.tum");
    ASSERT_EQ(back.size(), tr.size());
    for (size_t i = 0; i < tr.size(); i++)
    {
        EXPECT_NEAR(back[i].t, tr[i].t, 1e-6);
        EXPECT_LT((back[i].T.matrix() - tr[i].T.matrix()).norm(), 1e-8);
    }
}

TEST(Trajectory, MalformedLineNamesFileAndLine)
{
    const auto dir = locus::test::scratchDir("tum_bad");
    std::ofstream(dir + "/b.tum") << "# header\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0\n";
    try
    {
        locus::readTum(dir + "/b.tum");
        FAIL() << "expected an error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("b.tum:3"), std::string::npos) << e.what();
    }
    std::ofstream(dir + "/c.tum") << "1 0 0 0 0 0 0 2\n";
    EXPECT_THROW(locus::readTum(dir + "/c.tum"), locus::Error);
}

TEST(Trajectory, IncrementalWriterKeepsEveryLine)
{
    const auto dir = locus::test::scratchDir("tum_inc");
    {
        locus::TumWriter w(dir + "/i.tum");
        locus::StampedPose p;
        p.t = 1.0;
        w.write(p);
        p.t = 2.0;
        w.write(p);
        // Readable before the writer closes (flushed per line).
        EXPECT_EQ(locus::readTum(dir + "/i.tum").size(), 2u);
    }
}

TEST(Trajectory, CPose3DConversionRoundTrip)
{
    const mrpt::poses::CPose3D p(1, 2, 3, 0.3, -0.2, 0.1);
    const auto T = locus::toIsometry(p);
    const auto q = locus::toCPose3D(T);
    EXPECT_NEAR((p.asVectorVal() - q.asVectorVal()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(T.translation().y(), 2.0, 1e-15);
}
