// makeLocalMap: types, parameter validation (one-line locus::Error naming the field), bad input.
#include <locus/common/Error.h>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
std::string errorOf(const LocalMapParams& p)
{
    try
    {
        makeLocalMap(p);
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(MapFactory, CreatesEachTypeByName)
{
    for (const char* t : {"double_buffered", "ikd_tree", "voxel_hash"})
    {
        LocalMapParams p;
        p.type = t;
        auto m = makeInspectableMap(p);
        EXPECT_STREQ(m->typeName(), t);
        EXPECT_EQ(m->size(), 0u);
        std::vector<MapNeighbor> res;
        EXPECT_EQ(m->knn(Eigen::Vector3f::Zero(), 3, res), 0u);
        EXPECT_EQ(m->radiusSearch(Eigen::Vector3f::Zero(), 1.0f, res), 0u);
        std::uint32_t idx;
        float d2;
        const float q[3] = {0, 0, 0};
        EXPECT_FALSE(m->target()->nearest(q, 1.0f, idx, d2));
    }
}

TEST(MapFactory, RejectsBadParametersNamingTheField)
{
    LocalMapParams p;
    p.type = "octomap";
    EXPECT_NE(errorOf(p).find("unknown map type 'octomap'"), std::string::npos) << errorOf(p);
    struct Case
    {
        const char* type;
        void (*set)(LocalMapParams&);
        const char* field;
    };
    const Case cases[] = {
        {"double_buffered", [](LocalMapParams& q) { q.windowHalfSize = 0; }, "windowHalfSize"},
        {"ikd_tree", [](LocalMapParams& q) { q.recenterDistance = 100; }, "recenterDistance"},
        {"voxel_hash", [](LocalMapParams& q) { q.voxelLeaf = -1; }, "voxelLeaf"},
        {"double_buffered", [](LocalMapParams& q) { q.kdLeafMaxSize = 0; }, "kdLeafMaxSize"},
        {"ikd_tree", [](LocalMapParams& q) { q.ikdDeleteRatio = 0; }, "ikdDeleteRatio"},
        {"ikd_tree", [](LocalMapParams& q) { q.ikdBalanceRatio = 1.0; }, "ikdBalanceRatio"},
        {"voxel_hash", [](LocalMapParams& q) { q.voxelSize = 0; }, "voxelSize"},
        {"voxel_hash", [](LocalMapParams& q) { q.voxelMaxPoints = 0; }, "voxelMaxPoints"},
        {"double_buffered", [](LocalMapParams& q) { q.refineNormalsK = 2; }, "refineNormalsK"},
        {"ikd_tree", [](LocalMapParams& q) { q.refineNormalsK = 20; }, "refineNormalsK"},
        {"voxel_hash", [](LocalMapParams& q) { q.refineNormalsK = 20; }, "refineNormalsK"},
    };
    for (const auto& c : cases)
    {
        LocalMapParams q;
        q.type = c.type;
        c.set(q);
        const std::string e = errorOf(q);
        EXPECT_NE(e.find(c.field), std::string::npos) << c.field << ": '" << e << "'";
        EXPECT_EQ(e.find('\n'), std::string::npos);
    }
}

TEST(MapFactory, InsertWithoutNormalsIsAnError)
{
    for (const char* t : {"double_buffered", "ikd_tree", "voxel_hash"})
    {
        LocalMapParams p;
        p.type = t;
        auto m = makeLocalMap(p);
        PointCloud c;
        c.push_back(1, 2, 3);
        EXPECT_THROW(m->insert(c), Error) << t;
        c.nx = {0};  // inconsistent channels
        EXPECT_THROW(m->insert(c), Error) << t;
        EXPECT_EQ(m->size(), 0u);
    }
}
}  // namespace
}  // namespace locus::test
