// The iterated error-state Kalman update in information form
// (FAST-LIO2 / FAST-LIVO2 IEKF). See iterated_update.hpp for the equations.
#include <hylivo/lio/iterated_update.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio {

Se3 pose_correction(const State& prior, const State& post) {
  const Eigen::Matrix3d dR = post.R_world_imu * prior.R_world_imu.transpose();
  return {dR, post.p_world_imu - dR * prior.p_world_imu};
}

State boxplus(const State& x, const StateVector& d) {
  State out = x;
  out.R_world_imu = x.R_world_imu * exp_so3(d.segment<3>(kRot));
  out.p_world_imu += d.segment<3>(kPos);
  out.inv_exposure += d(kExp);
  out.v_world += d.segment<3>(kVel);
  out.bg += d.segment<3>(kBg);
  out.ba += d.segment<3>(kBa);
  out.g_world += d.segment<3>(kGrav);
  return out;
}

StateVector boxminus(const State& a, const State& b) {
  StateVector d;
  d.segment<3>(kRot) = log_so3(b.R_world_imu.transpose() * a.R_world_imu);
  d.segment<3>(kPos) = a.p_world_imu - b.p_world_imu;
  d(kExp) = a.inv_exposure - b.inv_exposure;
  d.segment<3>(kVel) = a.v_world - b.v_world;
  d.segment<3>(kBg) = a.bg - b.bg;
  d.segment<3>(kBa) = a.ba - b.ba;
  d.segment<3>(kGrav) = a.g_world - b.g_world;
  return d;
}

namespace {

/// J = ∂(x_j ⊞ δ ⊟ x_prior)/∂δ at δ = 0: identity except Jr⁻¹ of the rotation offset.
StateMatrix prior_jacobian(const StateVector& dx) {
  StateMatrix J = StateMatrix::Identity();
  J.block<3, 3>(kRot, kRot) = right_jacobian_inverse(dx.segment<3>(kRot));
  return J;
}

struct Step {
  StateVector delta;
  StateMatrix information;  ///< HᵀR⁻¹H + Jᵀ P⁻¹ J at this linearisation point
};

/// Solves (HᵀR⁻¹H + JᵀP⁻¹J) δ = HᵀR⁻¹z − JᵀP⁻¹ dx.
Step solve_step(const State& x, const State& prior, const StateMatrix& prior_info,
                const NormalEquations& eq) {
  const StateVector dx = boxminus(x, prior);
  const StateMatrix J = prior_jacobian(dx);
  const StateMatrix JtPinv = J.transpose() * prior_info;
  Step s;
  s.information = eq.HtRinvH + JtPinv * J;
  const StateVector rhs = eq.HtRinvz - JtPinv * dx;
  s.delta = s.information.ldlt().solve(rhs);
  return s;
}

bool converged(const StateVector& delta, const IteratedUpdateOptions& o) {
  return delta.segment<3>(kRot).norm() < o.converge_rot_rad &&
         delta.segment<3>(kPos).norm() < o.converge_pos_m;
}

StateMatrix symmetrised_inverse(const StateMatrix& information) {
  StateMatrix P = information.ldlt().solve(StateMatrix::Identity());
  return 0.5 * (P + P.transpose());
}

}  // namespace

IteratedUpdateResult iterated_update(State& state, const MeasurementModel& model,
                                     const IteratedUpdateOptions& options) {
  IteratedUpdateResult result;
  const State prior = state;
  const StateMatrix prior_info = symmetrised_inverse(prior.P);
  NormalEquations eq;
  State previous = state;
  StateMatrix last_information = StateMatrix::Zero();
  double previous_cost = 0.0;
  for (int it = 0; it < options.max_iterations; ++it) {
    eq.reset();
    if (!model(state, eq) || eq.count == 0) {
      if (it > 0) state = previous;  // lost every measurement: keep the last good step's origin
      break;
    }
    if (it == 0) result.initial_cost = eq.cost;
    if (options.reject_increasing_cost && it > 0 && eq.cost > previous_cost) {
      state = previous;
      ++result.rejected_steps;
      break;
    }
    const Step step = solve_step(state, prior, prior_info, eq);
    last_information = step.information;
    previous = state;
    previous_cost = eq.cost;
    result.final_cost = eq.cost;
    result.updated = true;
    result.iterations = it + 1;
    state = boxplus(state, step.delta);
    if (converged(step.delta, options)) {
      result.converged = true;
      break;
    }
  }
  if (!result.updated) {
    state = prior;
    return result;
  }
  // Posterior covariance: the inverse information of the last linearisation,
  // i.e. P⁺ = (I − K H) P expressed at the final estimate.
  state.P = symmetrised_inverse(last_information);
  return result;
}

}  // namespace hylivo::lio
