// The robust-adaptive planner of Leurent et al. 2020 (the seed's first row): friction theta is
// unknown, estimated from the transitions seen so far with a confidence box, and OPD plans on the
// interval predictor for that box, scoring each node by its worst case. `mode: nominal` plans on
// the point estimate instead.
#include "agents/interval_model.hpp"
#include "planners/friction_estimator.hpp"
#include "planners/model_view.hpp"
#include "planners/opd_tree.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

struct RobustParams {
  OpdLimits limits;                                            // budget, gamma, deadline_ms
  Eigen::Vector3d theta_min = Eigen::Vector3d::Constant(0.1);  // prior box, 1/s
  Eigen::Vector3d theta_max = Eigen::Vector3d::Constant(0.5);  // prior box, 1/s
  FrictionEstimatorParams estimator;
  bool nominal = false;  // plan on the point estimate, not the box
  ClearanceSource clearance = ClearanceSource::kSpheres;

  // No `friction`: the planner estimates it.
  void visit(FieldVisitor& v) {
    visit_opd_limits(v, limits);
    v.vector3("theta_min", theta_min, "1/s", closed(0, 100), "prior box of the friction, low end");
    v.vector3("theta_max", theta_max, "1/s", closed(0, 100), "prior box of the friction, high end");
    FrictionEstimatorParams& e = estimator;
    v.number("lambda", e.lambda, "", above(0, 1e6), "ridge regularisation of the estimate");
    v.number("delta", e.delta, "", open(0, 1), "confidence level parameter of the ellipsoid");
    v.number("parameter_bound", e.parameter_bound, "1/s", closed(0, 1000), "S: a bound on |theta|");
    v.number("noise_std", e.noise_std, "m/s", closed(0, 10),
             "sigma of the regression's noise (an integrator bias, see friction_estimator.hpp)");
    v.choice("mode", nominal, {{"robust", false}, {"nominal", true}},
             "plan on the confidence box's worst case, or on the point estimate");
    visit_clearance(v, clearance);
  }
  // One of its two trees is used (by mode), without reuse; a box step is an interval model's.
  PlannerCost cost() const {
    const double node_bytes =
        nominal ? sizeof(OpdTree<PlanningModel>::Node) : sizeof(OpdTree<IntervalModel>::Node);
    return {static_cast<double>(limits.budget),
            OpdTree<PlanningModel>::max_nodes(limits.budget, false), node_bytes, "budget"};
  }
  void check(const ConfigNode& section) const {
    if ((theta_min.array() > theta_max.array()).any()) {
      // Blame the one given: theta_max, or theta_min above theta_max's default.
      if (section.has("theta_max"))
        section.child("theta_max").fail("must be >= theta_min on every axis");
      section.child("theta_min")
          .fail("must be <= theta_max on every axis (theta_max is its default)");
    }
  }
};

class RobustPlanner final : public Planner {
 public:
  explicit RobustPlanner(const RobustParams& params)
      : params_(params), estimator_(params.estimator) {}

  void reset(std::uint64_t) override {
    estimator_.reset();
    has_last_ = false;
  }

  int decide(const Observation& observation) override {
    const PlanningContext& base = *observation.planning;
    const Eigen::Vector3d& p = observation.vehicle.position;
    const Eigen::Vector3d& v = observation.vehicle.velocity;
    if (has_last_) {
      estimator_.add(last_p_, last_v_, action_direction(last_action_), base.beta, base.period, p,
                     v);
    }
    // The confidence box, within the prior.
    const Eigen::Vector3d estimate = estimator_.estimate();
    const Eigen::Vector3d half = estimator_.half_width();
    theta_lo_ = (estimate - half).cwiseMax(params_.theta_min).cwiseMin(params_.theta_max);
    theta_hi_ = (estimate + half).cwiseMin(params_.theta_max).cwiseMax(params_.theta_min);

    int action;
    if (params_.nominal) {
      nominal_ = base;
      nominal_.friction = 0.5 * (params_.theta_min + params_.theta_max);  // before any data
      if (estimator_.transitions() > 0) {
        nominal_.friction = estimate.cwiseMax(params_.theta_min).cwiseMin(params_.theta_max);
      }
      nominal_.model = DiscreteModel::exact(nominal_.friction, base.beta, base.period);
      point_tree_.plan(PlanningModel(&nominal_, p, v), params_.limits);
      action = point_tree_.best_action();
      steps_ = point_tree_.model_steps();
    } else {
      interval_.base = &base;
      interval_.set_theta_box(theta_lo_, theta_hi_);
      box_tree_.plan(IntervalModel(&interval_, p, v), params_.limits);
      action = box_tree_.best_action();
      steps_ = box_tree_.model_steps();
    }
    last_p_ = p;
    last_v_ = v;
    last_action_ = action;
    has_last_ = true;
    return action;
  }
  ClearanceSource clearance_source() const override { return params_.clearance; }
  std::int64_t model_steps() const override { return steps_; }

 private:
  RobustParams params_;
  FrictionEstimator estimator_;
  Eigen::Vector3d theta_lo_, theta_hi_;
  Eigen::Vector3d last_p_, last_v_;
  int last_action_ = kHover;
  bool has_last_ = false;
  IntervalContext interval_;
  PlanningContext nominal_;
  OpdTree<IntervalModel> box_tree_;
  OpdTree<PlanningModel> point_tree_;
  std::int64_t steps_ = 0;
};

}  // namespace

PlannerKind robust_planner() {
  return declared_planner<RobustParams>(
      "robust", "robust-adaptive OPD (Leurent et al. 2020): worst case over a friction estimate",
      [](const RobustParams& params) -> std::unique_ptr<Planner> {
        return std::make_unique<RobustPlanner>(params);
      });
}

}  // namespace quadplan
