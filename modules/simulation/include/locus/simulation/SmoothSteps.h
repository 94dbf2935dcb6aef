#pragma once
// A C2 scalar profile built from smooth steps: headings, pitches, speeds and yaw rates of the
// simulated runs.
#include <vector>

namespace locus::simulation
{
/// value(x) = v0 + sum_j dv_j * S((x - a_j) / w_j), with non-overlapping steps and the smooth step
/// S(u) = u - sin(2 pi u) / (2 pi) on [0, 1] (0 before, 1 after). S' = 1 - cos(2 pi u) and
/// S'' = 2 pi sin(2 pi u) vanish at both ends, so the value and its first two derivatives are
/// continuous, and a step's peak slope is 2 dv / w. The integral from x = 0 is closed-form.
class SmoothSteps
{
   public:
    struct Value
    {
        double v = 0, d1 = 0, d2 = 0;  ///< value, first and second derivative
    };

    explicit SmoothSteps(double v0 = 0) : v0_(v0) {}

    /// Appends a step from `start` over `width` (> 0) changing the value by `delta`. Steps must
    /// come in order: start >= end() of the previous step, and start >= 0 for integral().
    void addStep(double start, double width, double delta);
    /// Appends a step that reaches `target` (delta = target - endValue()).
    void addStepTo(double start, double width, double target)
    {
        addStep(start, width, target - endValue());
    }

    Value eval(double x) const;
    double value(double x) const { return eval(x).v; }
    /// Integral of the value over [0, x], x >= 0.
    double integral(double x) const;

    /// The first step boundary (start or end of a step) strictly after x, +inf if none: the
    /// profile is analytic between boundaries (only C2 across them).
    double nextBoundaryAfter(double x) const;

    /// Where the last step ends (0 without steps).
    double end() const;
    /// The value after the last step.
    double endValue() const;
    double startValue() const { return v0_; }
    std::size_t stepCount() const { return steps_.size(); }

    /// The smooth step S and its integral J(u) = int_0^u S, for u in [0, 1].
    static double step(double u);
    static double stepIntegral(double u);

   private:
    struct Step
    {
        double a, w, dv, vBefore, integralAtStart;
    };
    const Step* stepAtOrBefore(double x) const;

    double v0_ = 0;
    std::vector<Step> steps_;
};

}  // namespace locus::simulation
