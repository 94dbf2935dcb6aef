#include <locus/common/Error.h>
#include <locus/simulation/SmoothSteps.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace locus::simulation
{
namespace
{
constexpr double kTwoPi = 2.0 * M_PI;
}

double SmoothSteps::step(double u)
{
    if (u <= 0) return 0;
    if (u >= 1) return 1;
    return u - std::sin(kTwoPi * u) / kTwoPi;
}

double SmoothSteps::stepIntegral(double u)
{
    if (u <= 0) return 0;
    if (u >= 1) return 0.5 + (u - 1);
    return 0.5 * u * u + (std::cos(kTwoPi * u) - 1.0) / (kTwoPi * kTwoPi);
}

void SmoothSteps::addStep(double start, double width, double delta)
{
    if (!(width > 0) || !std::isfinite(start) || !std::isfinite(delta))
        throw Error("SmoothSteps: step at " + std::to_string(start) +
                    " needs a finite delta and "
                    "a positive width");
    if (start < end() - 1e-9)
        throw Error("SmoothSteps: step at " + std::to_string(start) +
                    " overlaps the previous one (ends at " + std::to_string(end()) + ")");
    Step s;
    s.a = start;
    s.w = width;
    s.dv = delta;
    s.vBefore = endValue();
    s.integralAtStart = start >= 0 ? integral(start) : 0.0;
    steps_.push_back(s);
}

double SmoothSteps::nextBoundaryAfter(double x) const
{
    auto it = std::upper_bound(steps_.begin(), steps_.end(), x,
                               [](double v, const Step& s) { return v < s.a; });
    if (it != steps_.begin())
    {
        const Step& prev = *(it - 1);
        if (prev.a + prev.w > x) return prev.a + prev.w;
    }
    return it != steps_.end() ? it->a : std::numeric_limits<double>::infinity();
}

double SmoothSteps::end() const
{
    return steps_.empty() ? 0.0 : steps_.back().a + steps_.back().w;
}

double SmoothSteps::endValue() const
{
    return steps_.empty() ? v0_ : steps_.back().vBefore + steps_.back().dv;
}

const SmoothSteps::Step* SmoothSteps::stepAtOrBefore(double x) const
{
    auto it = std::upper_bound(steps_.begin(), steps_.end(), x,
                               [](double v, const Step& s) { return v < s.a; });
    if (it == steps_.begin()) return nullptr;
    return &*(it - 1);
}

SmoothSteps::Value SmoothSteps::eval(double x) const
{
    Value r;
    const Step* s = stepAtOrBefore(x);
    if (!s)
    {
        r.v = v0_;
        return r;
    }
    const double u = (x - s->a) / s->w;
    if (u >= 1)
    {
        r.v = s->vBefore + s->dv;
        return r;
    }
    r.v = s->vBefore + s->dv * step(u);
    r.d1 = s->dv / s->w * (1.0 - std::cos(kTwoPi * u));
    r.d2 = s->dv / (s->w * s->w) * kTwoPi * std::sin(kTwoPi * u);
    return r;
}

double SmoothSteps::integral(double x) const
{
    const Step* s = stepAtOrBefore(x);
    if (!s) return v0_ * x;
    const double u = (x - s->a) / s->w;
    if (u < 1) return s->integralAtStart + s->vBefore * (x - s->a) + s->dv * s->w * stepIntegral(u);
    return s->integralAtStart + s->vBefore * s->w + 0.5 * s->dv * s->w +
           (s->vBefore + s->dv) * (x - s->a - s->w);
}

}  // namespace locus::simulation
