#include "FrameTree.h"

#include <cstdio>
#include <set>

namespace locus::bag
{
bool FrameTree::add(const StaticTransform& t, bool locked)
{
    auto it = edges_.find(t.child);
    if (it != edges_.end() && it->second.locked && !locked) return false;
    edges_[t.child] = Edge{t, locked};
    return true;
}

bool FrameTree::has(const std::string& frame) const
{
    if (edges_.count(frame)) return true;
    for (const auto& e : edges_)
        if (e.second.t.parent == frame) return true;
    return false;
}

std::optional<std::pair<std::string, Eigen::Isometry3d>> FrameTree::toRoot(
    const std::string& f) const
{
    // T_root_f = T_root_a * T_a_b * ... * T_p_f, accumulated from f upwards.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    std::string cur = f;
    for (std::size_t steps = 0; steps <= edges_.size(); steps++)
    {
        const auto it = edges_.find(cur);
        if (it == edges_.end()) return std::make_pair(cur, T);
        T = it->second.t.T * T;
        cur = it->second.t.parent;
    }
    return std::nullopt;  // more steps than edges: a cycle
}

std::optional<Eigen::Isometry3d> FrameTree::lookup(const std::string& target,
                                                   const std::string& frame) const
{
    if (target == frame) return Eigen::Isometry3d::Identity();
    const auto a = toRoot(target), b = toRoot(frame);
    if (!a || !b || a->first != b->first) return std::nullopt;
    return a->second.inverse() * b->second;
}

std::vector<std::string> FrameTree::frames() const
{
    std::set<std::string> s;
    for (const auto& e : edges_)
    {
        s.insert(e.first);
        s.insert(e.second.t.parent);
    }
    return {s.begin(), s.end()};
}

std::vector<std::string> FrameTree::describe() const
{
    std::vector<std::string> out;
    for (const auto& e : edges_)
    {
        const Eigen::Vector3d p = e.second.t.T.translation();
        char buf[160];
        std::snprintf(buf, sizeof(buf), " xyz (%.4f %.4f %.4f)", p.x(), p.y(), p.z());
        out.push_back(e.second.t.parent + " -> " + e.first + buf + " from " + e.second.t.source);
    }
    return out;
}

}  // namespace locus::bag
