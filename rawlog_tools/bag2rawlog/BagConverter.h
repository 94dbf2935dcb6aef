#pragma once
// ROS1 bags -> observation-only MRPT rawlog: several bags merged by record time, every configured
// topic converted (RosConversions.h), sensor poses from the static frame tree, the output
// re-sorted by sensor time within a window, streamed to a gz rawlog with constant memory.
#include <cstddef>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "BagConfig.h"
#include "FrameTree.h"

namespace rosbag
{
class Bag;
}

namespace locus::bag
{
/// Per-sensor outcome of a conversion.
struct SensorReport
{
    std::string label, topic, rosType, mrptClass;
    bool found = false;  ///< the topic exists in at least one bag
    std::size_t messages = 0, written = 0, skipped = 0;
    std::string firstProblem;  ///< why the first skipped message was skipped
    std::string notes;         ///< dropped channels, clamped intensities, NaN points...
    std::string sensorPose;    ///< "x y z yaw pitch roll" (m, deg) of the last message
};

struct ConversionReport
{
    std::vector<SensorReport> sensors;
    std::size_t written = 0;
    std::size_t late = 0;  ///< observations older than one already written (window too short)
    std::size_t tfStaticTransforms = 0, tfOverriddenByConfig = 0;
    double firstStamp = 0, lastStamp = 0;  ///< UNIX s of the written observations
};

class BagConverter
{
   public:
    /// Opens every bag, reads /tf_static, checks every configured topic against the bags' topics
    /// and message types. Throws locus::Error naming the bag file or the config key.
    BagConverter(BagConfig cfg, const std::vector<std::string>& bagPaths);
    ~BagConverter();
    BagConverter(const BagConverter&) = delete;
    BagConverter& operator=(const BagConverter&) = delete;

    /// Converts everything into `outRawlog`. `progress` (may be null) receives a progress line
    /// now and then.
    ConversionReport convert(const std::string& outRawlog, std::ostream* progress = nullptr);

    const FrameTree& frames() const { return tree_; }
    const BagConfig& config() const { return cfg_; }

    /// Topics, message types and counts of each bag, and its tf_static frames (for --info).
    static void describeBags(const std::vector<std::string>& bagPaths, std::ostream& out);

   private:
    struct Impl;
    BagConfig cfg_;
    FrameTree tree_;
    std::unique_ptr<Impl> impl_;
};

/// Opens a bag for reading; throws locus::Error naming the file if it is missing or not a
/// readable ROS1 bag.
std::unique_ptr<rosbag::Bag> openBag(const std::string& path);

/// Describes a CPose3D as "x y z yaw pitch roll" (metres, degrees).
std::string poseText(double x, double y, double z, double yaw, double pitch, double roll);

}  // namespace locus::bag
