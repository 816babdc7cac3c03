#pragma once
// The iterated error-state Kalman update in information form, shared by the
// LiDAR (point-to-plane) and camera (photometric) measurement models.
//
// Each iteration j linearises the model at the current estimate x_j, which fills
// the normal equations  HᵀR⁻¹H, HᵀR⁻¹z  (z = measured − predicted residual
// vector, H = ∂h/∂δx at x_j); the update is
//   δ = (HᵀR⁻¹H + P⁻¹)⁻¹ (HᵀR⁻¹z − P⁻¹ J (x_j ⊟ x_prior)) ,  x_{j+1} = x_j ⊞ δ
// and the covariance after the last iteration P⁺ = (I − K H) P
// (FAST-LIVO2 / FAST-LIO2 IEKF; J is the right Jacobian correction of the
// prior's rotation block). Models re-associate at every iteration.
#include <functional>

#include <hylivo/lio/manifold.hpp>
#include <hylivo/lio/state.hpp>

namespace hylivo::lio {

struct NormalEquations {
  StateMatrix HtRinvH = StateMatrix::Zero();
  StateVector HtRinvz = StateVector::Zero();
  int count = 0;      ///< number of scalar measurements used
  double cost = 0.0;  ///< Σ zᵀR⁻¹z at this linearisation point
  void reset() {
    HtRinvH.setZero();
    HtRinvz.setZero();
    count = 0;
    cost = 0.0;
  }
};

/// Fills `eq` (already reset) linearised at `x`; returns false if no usable
/// measurement (the update is then skipped).
using MeasurementModel = std::function<bool(const State& x, NormalEquations& eq)>;

struct IteratedUpdateOptions {
  int max_iterations = 5;
  double converge_rot_rad = 1.745e-4;  ///< 0.01 deg
  double converge_pos_m = 0.0015;
  /// Camera update: reject an iteration step that increases the cost and stop.
  bool reject_increasing_cost = false;
};

struct IteratedUpdateResult {
  int iterations = 0;
  bool converged = false;
  bool updated = false;        ///< false when the model had no measurement
  int rejected_steps = 0;      ///< steps undone because the cost increased
  double initial_cost = 0.0;
  double final_cost = 0.0;
};

/// Runs the iterated update on `state` in place (mean and covariance).
IteratedUpdateResult iterated_update(State& state, const MeasurementModel& model,
                                     const IteratedUpdateOptions& options);

/// x ⊞ δ (rotation: R·Exp(δθ); others additive).
State boxplus(const State& x, const StateVector& delta);
/// a ⊟ b such that b ⊞ (a ⊟ b) = a.
StateVector boxminus(const State& a, const State& b);
/// The rigid motion of the world an update applied to the body pose, T_post·T_prior⁻¹:
/// points placed in the world with `prior` (a scan) move with it to where `post` puts them.
Se3 pose_correction(const State& prior, const State& post);

}  // namespace hylivo::lio
