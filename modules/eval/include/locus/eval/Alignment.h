#pragma once
#include <locus/eval/Association.h>
#include <locus/eval/Umeyama.h>

#include <string>

namespace locus
{
/// How the estimated trajectory is brought into the ground-truth frame before computing errors.
enum class Alignment
{
    None,    ///< compare as given
    Origin,  ///< est' = gt_0 * est_0^-1 * est: the first matched poses coincide
    SE3,     ///< rigid Umeyama fit on the matched positions
    Sim3     ///< Umeyama fit with scale (for scale-ambiguous estimates)
};

/// "none" | "origin" | "se3" | "sim3"; throws locus::Error naming the bad value otherwise.
Alignment parseAlignment(const std::string& name);
const char* alignmentName(Alignment a);

struct AlignmentResult
{
    /// Transform applied on the left of every estimated pose (positions: s R p + t, rotations R
    /// R_est).
    Similarity3 transform;
    bool degenerate = false;  ///< see UmeyamaResult::degenerate (se3/sim3 only)
};

/// Computes the alignment from the pairs and applies it to every `est` pose in place.
AlignmentResult alignTrajectory(PosePairs& pairs, Alignment mode);

}  // namespace locus
