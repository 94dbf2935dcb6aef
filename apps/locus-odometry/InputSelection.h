#pragma once
// Which observations of the input rawlog a batch run processes (--sensor-label, --skip-first-n,
// --only-first-n).
#include <mrpt/obs/CObservation.h>

#include <cstddef>
#include <regex>
#include <string>

namespace locus
{
struct InputSelectionOptions
{
    /// ECMAScript regular expression the whole sensor label of a lidar / range-scan observation
    /// must match (empty: every label).
    std::string sensorLabel;
    std::size_t skipFirst = 0;  ///< lidar observations (of the matching labels) dropped first
    std::size_t onlyFirst = 0;  ///< then at most this many processed (0: all)
};

/// Lidar and range-scan observations are selected by label and position; the other observations
/// (IMU, odometry, ...) always pass, so priors keep their history.
class InputSelection
{
   public:
    enum class Verdict
    {
        Process,
        Drop,
        Stop,  ///< --only-first-n reached: the run ends here
    };
    /// Throws locus::Error naming --sensor-label for an invalid regular expression.
    explicit InputSelection(const InputSelectionOptions& options);

    Verdict classify(const mrpt::obs::CObservation& obs);
    std::size_t lidarSeen() const { return seen_; }
    std::size_t droppedByLabel() const { return byLabel_; }

   private:
    InputSelectionOptions options_;
    std::regex label_;
    std::size_t seen_ = 0, byLabel_ = 0;
};

}  // namespace locus
