#pragma once
// Static frame tree (tf_static semantics): each child frame has one parent and a fixed
// T_parent_child; poses between any two connected frames are found by chaining.
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "BagConfig.h"

namespace locus::bag
{
class FrameTree
{
   public:
    /// Adds (or replaces) the transform of `t.child`. A transform marked `locked` (from the
    /// config) is never replaced by a later unlocked one (from a bag): config overrides tf.
    /// Returns false if the transform was ignored because of a lock.
    bool add(const StaticTransform& t, bool locked);

    /// T_target_frame (the pose of `frame` in `target`), by chaining parent->child transforms
    /// through the common root; nullopt if the frames are not connected (or a cycle is found).
    std::optional<Eigen::Isometry3d> lookup(const std::string& target,
                                            const std::string& frame) const;

    bool has(const std::string& frame) const;
    /// Frames known (children and parents), sorted.
    std::vector<std::string> frames() const;
    /// "child <- parent (source)" lines, for --info and error messages.
    std::vector<std::string> describe() const;
    std::size_t size() const { return edges_.size(); }

   private:
    struct Edge
    {
        StaticTransform t;
        bool locked = false;
    };
    /// T_root_frame and the root's name; nullopt on a cycle.
    std::optional<std::pair<std::string, Eigen::Isometry3d>> toRoot(const std::string& f) const;

    std::map<std::string, Edge> edges_;  // by child
};

}  // namespace locus::bag
