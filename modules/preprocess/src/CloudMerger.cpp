#include <locus/common/Error.h>
#include <locus/preprocess/CloudMerger.h>

#include <algorithm>

namespace locus
{
CloudMerger::CloudMerger(const CloudMergerParams& p) : p_(p)
{
    if (!(p.syncTolerance >= 0)) throw Error("CloudMerger: syncTolerance must be >= 0");
    if (!(p.healthTimeout > 0)) throw Error("CloudMerger: healthTimeout must be > 0");
}

void CloudMerger::updateHealth(double now)
{
    newest_ = std::max(newest_, now);
    for (auto& [label, seen] : lastSeen_)
    {
        const bool alive = newest_ - seen <= p_.healthTimeout;
        bool& was = alive_[label];
        if (was && !alive) events_.push_back({newest_, label, false});
        was = alive;
    }
}

bool CloudMerger::cycleComplete() const
{
    for (const auto& entry : alive_)
    {
        if (!entry.second) continue;
        const std::string& label =
            entry.first;  // (a structured binding cannot be captured in C++17)
        const bool present = std::any_of(pending_.begin(), pending_.end(),
                                         [&](const Part& p) { return p.label == label; });
        if (!present) return false;
    }
    return !pending_.empty();
}

void CloudMerger::emit(MergedScan& out)
{
    out.lidars.clear();
    double t0 = pending_.front().stamp;
    for (const Part& p : pending_) t0 = std::min(t0, p.stamp);
    out.stamp = t0;
    Eigen::Vector3f vp = Eigen::Vector3f::Zero();
    for (const Part& p : pending_)
    {
        out.lidars.push_back(p.label);
        vp += p.origin;
    }
    out.viewpoint = vp / float(pending_.size());
    if (pending_.size() == 1)
    {
        // One lidar: hand its buffers over (no copy); its own per-point time, if any, is kept.
        std::swap(out.body, pending_.front().cloud);
    }
    else
    {
        out.body.clear();
        const bool withI =
            std::all_of(pending_.begin(), pending_.end(),
                        [](const Part& p) { return p.cloud.hasIntensity() || p.cloud.empty(); });
        for (const Part& p : pending_)
        {
            const PointCloud& c = p.cloud;
            const float dt = float(p.stamp - t0);
            out.body.x.insert(out.body.x.end(), c.x.begin(), c.x.end());
            out.body.y.insert(out.body.y.end(), c.y.begin(), c.y.end());
            out.body.z.insert(out.body.z.end(), c.z.begin(), c.z.end());
            if (withI)
                out.body.intensity.insert(out.body.intensity.end(), c.intensity.begin(),
                                          c.intensity.end());
            // per-point time relative to the cycle stamp: the lidar's own time plus its offset
            const std::size_t off = out.body.time.size();
            out.body.time.resize(off + c.size(), dt);
            if (c.hasTime())
                for (std::size_t i = 0; i < c.size(); i++) out.body.time[off + i] += c.time[i];
        }
    }
    // Keep the parts' buffers for reuse: move them to the spare pool.
    for (Part& p : pending_) spare_.push_back(std::move(p.cloud));
    pending_.clear();
    haveEmitted_ = true;
    lastEmitStamp_ = t0;
    lastEmitLabels_ = out.lidars;
}

bool CloudMerger::add(const std::string& label, double stamp, const PointCloud& cloud,
                      const Eigen::Vector3f& origin, MergedScan& out)
{
    if (lastSeen_.empty())
        for (const auto& e : p_.expectedLidars)
        {
            lastSeen_[e] = stamp;
            alive_[e] = true;
        }
    const bool known = lastSeen_.count(label) > 0;
    if (known && !alive_[label]) events_.push_back({stamp, label, true});
    lastSeen_[label] = stamp;
    alive_[label] = true;
    updateHealth(stamp);
    if (!known) alive_[label] = true;

    // A cloud whose cycle was already emitted (e.g. a lidar just back after a drop-out, arriving
    // after its peers) would make a scan of its own: drop it and count it.
    if (pending_.empty() && haveEmitted_ && std::abs(stamp - lastEmitStamp_) <= p_.syncTolerance &&
        std::find(lastEmitLabels_.begin(), lastEmitLabels_.end(), label) == lastEmitLabels_.end())
    {
        lateDropped_++;
        return false;
    }
    bool ready = false;
    if (!pending_.empty())
    {
        double t0 = pending_.front().stamp;
        for (const Part& p : pending_) t0 = std::min(t0, p.stamp);
        const bool sameLidar = std::any_of(pending_.begin(), pending_.end(),
                                           [&](const Part& p) { return p.label == label; });
        if (sameLidar || std::abs(stamp - t0) > p_.syncTolerance)
        {
            emit(out);
            ready = true;
        }
    }
    Part part{label, stamp, PointCloud(), origin};
    if (!spare_.empty())
    {
        part.cloud = std::move(spare_.back());
        spare_.pop_back();
    }
    part.cloud = cloud;  // copy into reused buffers
    pending_.push_back(std::move(part));
    if (!ready && cycleComplete())
    {
        emit(out);
        ready = true;
    }
    return ready;
}

bool CloudMerger::flush(MergedScan& out)
{
    if (pending_.empty()) return false;
    emit(out);
    return true;
}

std::vector<std::string> CloudMerger::aliveLidars() const
{
    std::vector<std::string> v;
    for (const auto& [label, alive] : alive_)
        if (alive) v.push_back(label);
    return v;
}

}  // namespace locus
