#pragma once
// `logpsm analyze` runners (flags are parsed in analyze_cli.cpp).
#include <string>
#include <vector>

namespace logpsm::app {

struct AnalyzeCommon {
  double fn = 1000, fov = 60;
  bool cos_theta = false;
};

struct Table4Options {
  AnalyzeCommon common;
  int samples = 91;
  std::string format = "md";  // csv | md
  std::string algos;          // empty: Table IV's rows and the bound
  std::string out;            // empty: stdout
};
int run_analyze_table4(const Table4Options& o);

struct CurveOptions {
  AnalyzeCommon common;
  std::string algos;
  int steps = 180;
  double azimuth = 0;
  std::string out, plot;
};
int run_analyze_curve(const CurveOptions& o);

struct FaceOptions {
  AnalyzeCommon common;
  std::string light, point, face = "bottom", algo, out;
  bool has_gamma = false;
  double gamma = 90, azimuth = 0;
  int steps = 100;
};
int run_analyze_face(const FaceOptions& o);

}  // namespace logpsm::app
