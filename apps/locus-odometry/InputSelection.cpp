#include "InputSelection.h"

#include <locus/common/Error.h>
#include <locus/preprocess/ObservationProcessor.h>

namespace locus
{
InputSelection::InputSelection(const InputSelectionOptions& options) : options_(options)
{
    try
    {
        label_ = std::regex(options_.sensorLabel.empty() ? ".*" : options_.sensorLabel);
    }
    catch (const std::regex_error& e)
    {
        throw Error("--sensor-label: '" + options_.sensorLabel + "' is not a regular expression (" +
                    e.what() + ")");
    }
}

InputSelection::Verdict InputSelection::classify(const mrpt::obs::CObservation& obs)
{
    if (!ObservationProcessor::carriesPoints(obs)) return Verdict::Process;
    if (!std::regex_match(obs.sensorLabel, label_))
    {
        byLabel_++;
        return Verdict::Drop;
    }
    seen_++;
    if (seen_ <= options_.skipFirst) return Verdict::Drop;
    if (options_.onlyFirst > 0 && seen_ > options_.skipFirst + options_.onlyFirst)
        return Verdict::Stop;
    return Verdict::Process;
}

}  // namespace locus
