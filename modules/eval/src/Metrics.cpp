#include <locus/common/Error.h>
#include <locus/eval/Metrics.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

namespace locus
{
double rotationAngleDeg(const Eigen::Matrix3d& R)
{
    // Through the quaternion: angle = 2 atan2(|v|, |w|) keeps full precision near 0, unlike
    // acos((tr R - 1) / 2).
    const Eigen::Quaterniond q(R);
    const double angle = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
    return angle * 180.0 / M_PI;
}

AbsoluteError computeAbsoluteError(const PosePairs& pairs)
{
    AbsoluteError a;
    a.count = pairs.size();
    if (pairs.empty()) return a;
    std::vector<double> err(pairs.size());
    const std::vector<double> dist = gtPathDistances(pairs);
    double sum = 0, sum2 = 0, rotSum = 0;
    Eigen::Vector3d body2 = Eigen::Vector3d::Zero(), rot2 = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < pairs.size(); i++)
    {
        const Eigen::Matrix3d Rgt = pairs[i].gt.T.linear();
        const Eigen::Vector3d d = pairs[i].est.T.translation() - pairs[i].gt.T.translation();
        const double e = d.norm();
        err[i] = e;
        sum += e;
        sum2 += e * e;
        const Eigen::Vector3d body = Rgt.transpose() * d;
        if (e > a.transMax || i == 0)
        {
            a.maxAtDistance = dist[i];
            a.maxBody = body;
        }
        a.transMax = std::max(a.transMax, e);
        const Eigen::Matrix3d dR = Rgt.transpose() * pairs[i].est.T.linear();
        const double r = rotationAngleDeg(dR);
        rotSum += r;
        a.rotMaxDeg = std::max(a.rotMaxDeg, r);
        const Eigen::AngleAxisd aa(dR);
        const Eigen::Vector3d rv = aa.axis() * (aa.angle() * 180.0 / M_PI);
        for (int k = 0; k < 3; k++)
        {
            body2(k) += body(k) * body(k);
            rot2(k) += rv(k) * rv(k);
            a.bodyTrans[k].maxAbs = std::max(a.bodyTrans[k].maxAbs, std::abs(body(k)));
            a.bodyRotDeg[k].maxAbs = std::max(a.bodyRotDeg[k].maxAbs, std::abs(rv(k)));
        }
    }
    const double n = static_cast<double>(pairs.size());
    for (int k = 0; k < 3; k++)
    {
        a.bodyTrans[k].rmse = std::sqrt(body2(k) / n);
        a.bodyRotDeg[k].rmse = std::sqrt(rot2(k) / n);
    }
    a.transMean = sum / n;
    a.transRmse = std::sqrt(sum2 / n);
    double var = 0;
    for (double e : err) var += (e - a.transMean) * (e - a.transMean);
    a.transStd = std::sqrt(var / n);
    a.rotMeanDeg = rotSum / n;
    // Median: middle element, or mean of the two middle elements for an even count.
    const std::size_t mid = err.size() / 2;
    std::nth_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(mid), err.end());
    a.transMedian = err[mid];
    if (err.size() % 2 == 0)
    {
        const double lower =
            *std::max_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(mid));
        a.transMedian = 0.5 * (a.transMedian + lower);
    }
    return a;
}

std::vector<double> gtPathDistances(const PosePairs& pairs)
{
    std::vector<double> d(pairs.size(), 0.0);
    for (std::size_t i = 1; i < pairs.size(); i++)
        d[i] = d[i - 1] + (pairs[i].gt.T.translation() - pairs[i - 1].gt.T.translation()).norm();
    return d;
}

std::vector<SegmentError> computeRelativeError(const PosePairs& pairs,
                                               const std::vector<double>& lengths,
                                               std::vector<double>* skipped)
{
    const std::vector<double> dist = gtPathDistances(pairs);
    std::vector<SegmentError> out;
    for (double L : lengths)
    {
        if (!(L > 0) || !std::isfinite(L))
            throw Error("segments: segment length must be > 0, got " + std::to_string(L));
        SegmentError s;
        s.length = L;
        double transSum = 0, rotSum = 0;
        // The distance is monotonic, so j only moves forward as i does.
        std::size_t j = 0;
        for (std::size_t i = 0; i < pairs.size(); i++)
        {
            if (j < i) j = i;
            while (j < pairs.size() && dist[j] - dist[i] < L) j++;
            if (j == pairs.size()) break;  // no later start can reach L either
            const Eigen::Isometry3d dGt = pairs[i].gt.T.inverse() * pairs[j].gt.T;
            const Eigen::Isometry3d dEst = pairs[i].est.T.inverse() * pairs[j].est.T;
            const Eigen::Isometry3d E = dGt.inverse() * dEst;
            transSum += E.translation().norm() / L * 100.0;
            rotSum += rotationAngleDeg(E.linear()) / L;
            s.segments++;
        }
        if (s.segments == 0)
        {
            if (skipped) skipped->push_back(L);
            continue;
        }
        s.transPercent = transSum / static_cast<double>(s.segments);
        s.rotDegPerM = rotSum / static_cast<double>(s.segments);
        out.push_back(s);
    }
    return out;
}

}  // namespace locus
