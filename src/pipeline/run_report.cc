#include "pipeline/run_report.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "pipeline/run_config.h"

namespace lvba {

namespace {

nlohmann::json Evaluation(const std::optional<EvaluationResult>& r) {
  if (!r) return nullptr;
  nlohmann::json full = nlohmann::json::parse(EvaluationReportJson(*r));
  full.erase("images");
  return full;
}

}  // namespace

std::string RunReportJson(const RunResult& r, const RunOptions& options, const std::string& inputs_json) {
  nlohmann::json j;
  j["inputs"] = nlohmann::json::parse(inputs_json);
  // "degraded": complete outputs, but some stage found nothing to optimise (see "degraded").
  j["status"] = r.degraded.empty() ? "ok" : "degraded";
  j["degraded"] = r.degraded;
  nlohmann::json metrics, details;
  for (const auto& [key, eval] : {std::pair<const char*, const std::optional<EvaluationResult>*>{"initial", &r.initial},
                                  {"after_lidar_ba", &r.after_lidar_ba},
                                  {"before_map_alignment", &r.before_map_alignment},
                                  {"final", &r.final}}) {
    const nlohmann::json e = Evaluation(*eval);
    metrics[key] = e.is_null() ? nlohmann::json(nullptr) : e["summary"];
    details[key] = e;
    if (*eval) {
      nlohmann::json per_image = nlohmann::json::array();
      for (const ImageEvaluation& im : (*eval)->images) per_image.push_back({{"name", im.name}, {"psnr", im.psnr}});
      details[key]["psnr_per_image"] = per_image;
    }
  }
  j["metrics"] = metrics;
  // All three evaluations share one protocol; without any there is none to state.
  const std::optional<EvaluationResult>& any = r.final ? r.final : r.after_lidar_ba ? r.after_lidar_ba : r.initial;
  j["evaluation_protocol"] = any ? nlohmann::json::parse(EvaluationProtocolJson(*any)) : nlohmann::json(nullptr);
  j["evaluations"] = details;
  j["counts"] = {{"images", r.counts.images},
                 {"points3D", r.counts.points3D},
                 {"observations", r.counts.observations},
                 {"matched_pairs", r.counts.matched_pairs},
                 {"map_points", r.counts.map_points},
                 {"plane_voxels", r.plane_voxels},
                 {"plane_points", r.plane_points},
                 {"plane_point_fraction", r.plane_point_fraction},
                 {"scene_points", r.local_points},
                 {"global_scene_points", r.global_points},
                 {"residual_blocks", r.residual_blocks},
                 {"lidar_lm_iterations", r.lidar_lm_iterations},
                 {"visual_lm_iterations", r.visual_lm_iterations}};
  j["photometric_noise"] = {{"sigma", r.photometric_sigma},
                            {"residual_spread", r.photometric_spread},
                            {"redundancy", r.photometric_redundancy}};
  j["flagged_frames"] = r.flagged_frames;
  j["guards"] = {{"lidar_ba_optimised", r.lidar_ba_optimised},
                 {"lidar_ba_skipped", options.lidar.skip_ba},
                 {"lidar_fixed_scans", r.lidar_fixed_scans},
                 {"visual_frames_kept_at_input", r.flagged_frames}};
  // Eigen is column-major: the transpose's storage is the matrix row by row (rig.yaml's order).
  const Eigen::Matrix4d transposed = r.refined_lidar_from_cam.ToMatrix4d().transpose();
  const std::vector<double> refined_rows(transposed.data(), transposed.data() + 16);
  j["extrinsic_correction"] = {
      {"rotation_deg", RotationDifferenceDeg(r.extrinsic_correction.rotation, Eigen::Quaterniond::Identity())},
      {"translation_m", r.extrinsic_correction.translation.norm()},
      {"refined_lidar_from_cam_row_major", refined_rows}};
  // A correction's evidence (D's, each E's): one sigma per camera axis (x right, y down, z
  // forward) of its rotation, the rotation as estimated (also when then held at identity), its
  // chi-square from identity and whether it was held.
  auto add_evidence = [](const CorrectionEvidence& evidence, nlohmann::json* out) {
    nlohmann::json sigma = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) sigma.push_back(std::sqrt(evidence.covariance(k, k)) * 180 / M_PI);
    const Eigen::AngleAxisd e(evidence.estimated.rotation);
    const Eigen::Vector3d phi = e.angle() * e.axis() * 180 / M_PI;
    (*out)["estimated_rotation_vector_deg"] = {phi.x(), phi.y(), phi.z()};
    (*out)["rotation_sigma_deg"] = sigma;
    (*out)["chi2"] = evidence.chi2;
    (*out)["held"] = evidence.held();
    (*out)["kept_fraction"] = evidence.kept;
  };
  if (r.extrinsic_correction_evidence) add_evidence(*r.extrinsic_correction_evidence, &j["extrinsic_correction"]);
  for (const RunResult::RigCorrection& c : r.rig_corrections) {
    const Eigen::Matrix4d rows = c.refined_lidar_from_cam.ToMatrix4d().transpose();
    const Eigen::Vector3d centre = -(c.correction.rotation.inverse() * c.correction.translation);
    j["rig_corrections"].push_back(
        {{"camera", c.camera},
         {"rotation_deg", RotationDifferenceDeg(c.correction.rotation, Eigen::Quaterniond::Identity())},
         {"centre_moved_m", {centre.x(), centre.y(), centre.z()}},
         {"refined_lidar_from_cam_row_major", std::vector<double>(rows.data(), rows.data() + 16)}});
    if (c.evidence) {
      add_evidence(*c.evidence, &j["rig_corrections"].back());
    }
  }
  if (r.final_without_correction) {
    j["extrinsic_correction"]["final_without_correction"] = Evaluation(r.final_without_correction)["summary"];
  }
  if (r.alignment) {
    const MapAlignmentResult& a = *r.alignment;
    auto stats = [](std::vector<double> v) {
      if (v.empty()) return nlohmann::json(nullptr);
      std::sort(v.begin(), v.end());
      return nlohmann::json({{"median", v[v.size() / 2]}, {"max", v.back()}});
    };
    // Null when the two starts were not compared (alignment.prior_start off).
    auto compared = [&](double cost) { return a.start_compared ? nlohmann::json(cost) : nlohmann::json(nullptr); };
    double seen = 0;
    for (size_t v : a.voxels_seen) seen += double(v) / std::max<size_t>(a.voxels_seen.size(), 1);
    j["map_alignment"] = {{"map_voxels", a.map_voxels},
                          {"lm_iterations", a.iterations},
                          {"mean_voxels_seen", seen},
                          {"mean_cost_before", a.cost_before},
                          {"mean_cost_after", a.cost_after},
                          {"images_kept_at_input", a.kept_at_input},
                          {"start", {{"from", a.started_at_prior ? "priors" : "visual BA"},
                                     {"mean_cost_visual_ba", compared(a.start_cost_given)},
                                     {"mean_cost_priors", compared(a.start_cost_prior)}}},
                          {"moved_m", stats(a.moved_m)},
                          {"turned_deg", stats(a.turned_deg)}};
  } else {
    j["map_alignment"] = nullptr;
  }
  nlohmann::json exposures = nlohmann::json::array();
  for (double e : r.exposures) exposures.push_back(e);
  j["exposures"] = exposures;
  nlohmann::json timings = nlohmann::json::object();
  double total = 0;
  for (const StageTiming& t : r.timings) timings[t.stage] = t.seconds, total += t.seconds;
  timings["total"] = total;
  j["timings_s"] = timings;
  nlohmann::json stages = nlohmann::json::array();
  for (const StageTiming& t : r.timings) {
    stages.push_back({{"stage", t.stage}, {"seconds", t.seconds}, {"peak_rss_mib", t.peak_rss_mib}});
  }
  j["stages"] = stages;
  j["peak_rss_mib"] = r.peak_rss_mib;
  j["frame_reads"] = {{"images_decoded", r.frame_reads.images_decoded},
                      {"scans_read", r.frame_reads.scans_read},
                      {"reads_saved", r.frame_reads.hits},
                      {"cached_mib", static_cast<double>(r.frame_reads.bytes) / (1 << 20)}};
  j["options_yaml"] = ConfigToYaml(options);
  j["warnings"] = r.warnings;
  return j.dump(2);
}

}  // namespace lvba
