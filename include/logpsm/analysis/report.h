#pragma once
// Text forms of the analysis results: CSV (one header line, comma separated, no quoting needed:
// no field contains a comma) and Markdown. Non-finite numbers never reach the text: a field
// that would hold one is left empty (and compute_* already count such samples as failures).
#include "logpsm/analysis/storage.h"
#include "logpsm/plot/xy_plot.h"

#include <string>

namespace logpsm::analysis {

// "%.6g", or "" for NaN/Inf.
std::string fmt_number(double v, int digits = 6);

// How the light directions were sampled, what the mean averages over, whether the
// 1/cos^2(theta) factor is in, and what rel_mean is relative to: one sentence per line.
std::string table4_notes(const Table4& t);
// Header algorithm,min_s,max_s,max_over_min,mean_s,rel_mean,mean_maps; rows that could not be
// computed carry "not implemented" (or "failed: ...") in min_s and leave the rest empty.
std::string table4_csv(const Table4& t);
// The same as a Markdown table (3 significant digits, as the paper prints them) with the
// directions of the minimum and maximum, followed by the notes.
std::string table4_markdown(const Table4& t);

// algorithm,gamma_deg,azimuth_deg,S,R_s,R_t,maps
std::string curve_csv(const std::vector<CurvePoint>& points);
// The layout of an S(gamma) plot, without title or labels: gamma over 0..180 degrees (a tick every
// 30), S on a log axis over whole decades, lines without markers, 800x500 (also used for a sweep's
// curve.csv, lib/sweep/plots.cpp).
plot::XYPlot curve_plot_layout();
// The S(gamma) plot (one series per algorithm), and its SVG text with an XML prolog (a
// standalone file; plot::write_plot writes it with the PNG).
plot::PlotCanvas curve_plot(const std::vector<CurvePoint>& points, double fn, double fov_deg,
                            bool cos_theta);
std::string curve_svg(const std::vector<CurvePoint>& points, double fn, double fov_deg,
                      bool cos_theta);

// face,v,x,y,z,d_e,cos_phi_lx,cos_phi_ly,delta_b_t,delta_b_s,rho_b_t,rho_b_s[,partition,
// delta_l_t,delta_l_s,M_t,M_s]  (the plan columns only when a plan was evaluated)
std::string face_csv(const FaceProfile& p);

}  // namespace logpsm::analysis
