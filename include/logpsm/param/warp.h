#pragma once
// The logarithmic warp along t and the warping-strength functions of the paper.
//
// Normalisation used throughout: p in [0,1] is the linear (post-perspective) coordinate along t,
// y'' in [0,1] the position across the fitted body along the light-space y axis, k = W / n' the
// ratio of the body's extent W to the perspective near distance n'. Then (Eq. 73 with y0 = 0,
// y1 = W, a = n', rewritten)
//     p = (1 + k) y'' / (1 + k y'')
// and the LogPSM warp (Eq. 75) with c1 = -W / (W + n') = -k / (1 + k), c0 = -1 / log(1 + k):
//     t = c0 log(1 + c1 p) = -log1p(-k p / (1 + k)) / log1p(k).
// k = 0 is the uniform parameterization (n' = infinity); every formula below is written so that
// it is continuous into k = 0 without cancellation (log1p / expm1; docs/design.md sec. 5 and 8).
namespace logpsm {

class LogWarp {
 public:
  LogWarp() = default;  // identity (k = 0)
  explicit LogWarp(double k);

  double k() const { return k_; }
  bool identity() const { return k_ == 0.0; }
  double c0() const;  // Eq. 75; -infinity... for k = 0 the limit is reported as -inf
  double c1() const;  // Eq. 75; 0 for k = 0

  double t_of_p(double p) const;  // Eq. 75
  double p_of_t(double t) const;  // inverse, Eq. 82
  double dt_dp(double p) const;   // derivative of Eq. 75

 private:
  double k_ = 0.0;
  double log1p_k_ = 0.0;  // log1p(k), cached
};

// Eq. 76 with two corrections of the paper's text (eta = -1 below gamma_a; eta_c above gamma_c;
// docs/parameterizations.md, "Warp strength: the algorithms").
// gamma is folded to [0, 90] degrees (the function is symmetric about 90: a light behind the
// eye is handled like one in front). All angles in radians.
struct ShapingFunction {
  double gamma_a_over_theta = 0.5;  // gamma_a = theta / 2 (LogP), theta / 3 (P)
  double eta_b = -0.2;
  double eta_c = 1.0;  // 1 (LogP), 0 (P)

  static ShapingFunction logp() { return {0.5, -0.2, 1.0}; }
  static ShapingFunction p() { return {1.0 / 3.0, -0.2, 0.0}; }

  double eta(double gamma, double theta) const;
};

// Eq. 117: the perspective near distance n' for warping parameter eta in [-1, 1], body extent
// W_ly along the light-space y axis and f/n ratio alpha. Returns W_ly / n' (= k) so that
// eta = -1 (n' = infinity) is the exact value 0 rather than an overflow.
double k_from_eta(double eta, double alpha);

// LiSPSM's original falloff (Po): n' = (n + sqrt(n f)) / sin(gamma), returned as k = W / n'.
double k_lispsm_original(double W, double near, double far, double gamma);

}  // namespace logpsm
