#include "pipeline/pipeline.h"

#include <cstdio>

#include "pipeline/alignment_stage.h"
#include "pipeline/run_html_report.h"
#include "pipeline/run_steps.h"
#include "pipeline/run_report.h"
#include "pipeline/visual_stage.h"
#include "util/atomic_directory.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/peak_memory.h"
#include "util/progress.h"
#include "util/run_log.h"

namespace lvba {

RunResult RunPipeline(const Dataset& dataset, const RunOptions& options, const std::string& out_dir,
                      const std::string& inputs_json, bool overwrite) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  Dataset d = dataset;
  if (d.frame_cache == nullptr && options.frame_cache_mib > 0) {
    d.frame_cache = std::make_shared<FrameCache>(static_cast<size_t>(options.frame_cache_mib) << 20);
  }
  // Created first: an unwritable output folder fails before any work is done.
  AtomicDirectory out(out_dir, {"run", overwrite, DatasetInputPaths(d)});
  RunLog log(Progress::IsQuiet());
  RunResult result;
  log.Info("dataset: " + d.format + ", " + std::to_string(d.camera_frames.size()) + " camera frames, " +
           std::to_string(d.lidar_frames.size()) + " LiDAR frames");
  for (const std::string& w : d.warnings) log.Warn(w), result.warnings.push_back(w);

  std::vector<Rigid3d> input_lidar, input_cam;
  for (const LidarFrame& f : d.lidar_frames) input_lidar.push_back(f.world_from_lidar);
  for (const CameraFrame& f : d.camera_frames) input_cam.push_back(f.world_from_cam);
  const std::vector<double> ones(d.camera_frames.size(), 1.0);
  // report.html shows rendered-vs-raw panels of about four frames, before and after the visual BA
  // (none when it is skipped: there is no "after").
  const size_t panel_stride = std::max<size_t>(1, d.camera_frames.size() / 4);
  const bool panels_wanted = options.evaluate && !options.skip_visual_ba;
  auto with_panels = [&](const std::string& which) {
    EvaluationOptions o = options.evaluation;
    if (!panels_wanted) return o;
    o.dump_dir = out.path() + "/report_files/" + which;
    o.dump_stride = panel_stride;
    o.dump_map = false;
    return o;
  };
  if (options.evaluate) {
    StageClock clock("evaluate input poses", &result.timings, &log);
    result.initial = EvaluatePoses(d, input_lidar, input_cam, ones, with_panels("initial"), "input", &log);
  }

  LidarStageResult lidar;
  {
    StageClock clock(options.lidar.skip_ba ? "lidar stage (BA skipped)" : "lidar stage", &result.timings, &log);
    lidar = RunLidarStage(d, options.lidar);
  }
  for (const std::string& w : lidar.warnings) log.Warn(w), result.warnings.push_back(w);
  if (!lidar.ba.nothing_to_optimise.empty()) result.degraded.push_back(lidar.ba.nothing_to_optimise);
  result.plane_voxels = lidar.ba.plane_voxels;
  result.plane_point_fraction = lidar.ba.plane_point_fraction;
  result.plane_points = lidar.plane_points.size();
  result.lidar_lm_iterations = lidar.ba.lm_iterations;
  result.lidar_ba_optimised = lidar.ba.optimised;
  result.lidar_fixed_scans = lidar.ba.fixed_scans;
  result.world_from_lidar = lidar.world_from_lidar;
  result.world_from_cam = lidar.world_from_cam;
  result.exposures = ones;
  if (options.evaluate && !options.lidar.skip_ba) {
    StageClock clock("evaluate after LiDAR BA", &result.timings, &log);
    result.after_lidar_ba =
        EvaluatePoses(d, lidar.world_from_lidar, lidar.world_from_cam, ones, options.evaluation, "after LiDAR BA", &log);
  }

  std::optional<VisualStageResult> visual;
  if (!options.skip_visual_ba) {
    {
      StageClock clock("visual stage", &result.timings, &log);
      visual = RunVisualStage(d, lidar, options.visual);
    }
    for (const std::string& w : visual->ba.warnings) log.Warn(w), result.warnings.push_back(w);
    if (!visual->ba.nothing_to_optimise.empty()) result.degraded.push_back(visual->ba.nothing_to_optimise);
    result.world_from_cam = visual->world_from_cam;
    result.exposures = visual->exposures;
    result.local_points = visual->ba.local_points;
    result.global_points = visual->ba.global_points;
    result.residual_blocks = visual->ba.residual_blocks;
    result.visual_lm_iterations = visual->ba.iterations;
    result.photometric_sigma = visual->ba.noise.sigma;
    result.photometric_spread = visual->ba.noise.residual_spread;
    result.photometric_redundancy = visual->ba.noise.redundancy;
    result.flagged_frames = visual->ba.flagged_frames;
    result.extrinsic_correction = visual->ba.prior_correction;
    // One correction D for every image, so with several cameras it is the first camera's.
    result.refined_lidar_from_cam = d.rig.cameras[0].lidar_from_cam * visual->ba.prior_correction.Inverse();
    result.extrinsic_correction_evidence = visual->ba.correction_evidence;
    const CorrectionEvidence evidence_of_d = result.extrinsic_correction_evidence.value_or(CorrectionEvidence());
    char line[200];
    std::snprintf(line, sizeof(line),
                  "visual ba: extrinsic correction %.3f deg, %.4f m (chi-square %.1f, 3 dof: %s %.0f %% of %.3f deg)",
                  RotationDifferenceDeg(result.extrinsic_correction.rotation, Eigen::Quaterniond::Identity()),
                  result.extrinsic_correction.translation.norm(), evidence_of_d.chi2,
                  evidence_of_d.held() ? "not significant, held at identity," : "kept", 100 * evidence_of_d.kept,
                  RotationDifferenceDeg(evidence_of_d.estimated.rotation, Eigen::Quaterniond::Identity()));
    log.Info(line);
    const CameraCorrections corrections = RigCameraCorrections(d.rig, visual->ba);
    for (size_t k = 1; k < d.rig.cameras.size(); ++k) {
      const RigCamera& camera = d.rig.cameras[k];
      auto found = visual->ba.rig_corrections.find(camera.camera.camera_id);
      if (found == visual->ba.rig_corrections.end()) continue;  // images free: no E
      const Rigid3d& e = found->second;
      RunResult::RigCorrection c{camera.name, e, camera.lidar_from_cam * corrections.own[k].Inverse(), {}};
      auto evidence = visual->ba.rig_correction_evidence.find(camera.camera.camera_id);
      if (evidence != visual->ba.rig_correction_evidence.end()) c.evidence = evidence->second;
      result.rig_corrections.push_back(c);
      const Eigen::Vector3d centre = -(e.rotation.inverse() * e.translation);
      std::snprintf(line, sizeof(line),
                    "visual ba: rig correction of %s: %.3f deg, centre moved (%.4f, %.4f, %.4f) m (chi-square %.1f%s, %.0f %% kept)",
                    c.camera.c_str(), RotationDifferenceDeg(e.rotation, Eigen::Quaterniond::Identity()), centre.x(),
                    centre.y(), centre.z(), c.evidence ? c.evidence->chi2 : 0.0,
                    c.evidence && c.evidence->held() ? ": not significant, held at identity" : "",
                    c.evidence ? 100 * c.evidence->kept : 100.0);
      log.Info(line);
    }
    // It does not run when the patch BA found nothing to optimise: a scene without two views of
    // one textured plane gives it nothing to align either, and the input poses stay.
    const bool rigid_rig = d.rig.cameras.size() > 1 && options.visual.rig_rigid;
    const bool align = options.alignment.enabled && visual->ba.nothing_to_optimise.empty();
    if (options.alignment.enabled && !align) log.Info("map alignment: skipped, the visual BA kept the input poses");
    if (align && options.evaluate) {
      StageClock clock("evaluate before map alignment", &result.timings, &log);
      result.before_map_alignment = EvaluatePoses(d, result.world_from_lidar, result.world_from_cam, result.exposures,
                                                  options.evaluation, "before map alignment", &log);
    }
    if (align) {
      StageClock clock("map alignment", &result.timings, &log);
      result.alignment = RunMapAlignment(d, result.world_from_lidar, result.extrinsic_correction, result.exposures,
                                         options.lidar.min_range, rigid_rig, options.alignment, &result.world_from_cam);
      const MapAlignmentResult& a = *result.alignment;
      std::snprintf(line, sizeof(line),
                    "map alignment: %zu map voxels, %d LM iterations, mean cost %.1f -> %.1f, %zu images kept at input",
                    a.map_voxels, a.iterations, a.cost_before, a.cost_after, a.kept_at_input.size());
      log.Info(line);
    }
    if (options.evaluate) {
      StageClock clock("evaluate final poses", &result.timings, &log);
      result.final = EvaluatePoses(d, result.world_from_lidar, result.world_from_cam, result.exposures,
                                   with_panels("final"), "final", &log);
      if (options.visual.estimate_extrinsic_correction &&
          !(result.extrinsic_correction_evidence && result.extrinsic_correction_evidence->held())) {
        std::vector<Rigid3d> without = result.world_from_cam;
        for (size_t i = 0; i < without.size(); ++i) without[i] = without[i] * corrections.without_d[d.camera_frames[i].camera];
        result.final_without_correction = EvaluatePoses(d, result.world_from_lidar, without, result.exposures,
                                                        options.evaluation, "final without D", &log);
      }
    }
  } else if (result.after_lidar_ba) {
    result.final = result.after_lidar_ba;
  } else if (result.initial && options.lidar.skip_ba) {
    result.final = result.initial;
  }

  {
    StageClock clock("write outputs", &result.timings, &log);
    RunProducts products;
    products.dataset = &d;
    products.world_from_lidar = result.world_from_lidar;
    products.world_from_cam = result.world_from_cam;
    products.exposures = result.exposures;
    products.scene = visual ? &visual->ba.scene : nullptr;
    products.plane_points = &lidar.plane_points;
    products.map = options.evaluation.map;
    products.map_window_shots = options.evaluation.window_shots;
    // Every branch above evaluates the final poses and exposures over all frames, so its map is
    // the one to write.
    if (result.final) products.radiance_map = result.final->map;
    products.write_pcd = options.write_pcd;
    products.colour_points3D = options.colour_points3D;
    products.trainer = options.trainer;
    result.counts = WriteRunOutputs(products, out.path(), out_dir);
  }
  result.peak_rss_mib = PeakResidentMiB();
  if (d.frame_cache != nullptr) result.frame_reads = d.frame_cache->GetStats();
  {
    AtomicFile report(out.path() + "/report.json", false);
    report.stream() << RunReportJson(result, options, inputs_json) << "\n";
    report.Commit();
  }
  log.Info("outputs: " + std::to_string(result.counts.images) + " images, " + std::to_string(result.counts.points3D) +
           " points3D, " + std::to_string(result.counts.observations) + " observations -> " + out_dir);
  std::vector<std::string> panels;
  if (panels_wanted) {
    for (size_t i = 0; i < d.camera_frames.size(); i += panel_stride) panels.push_back(d.camera_frames[i].name);
  }
  WriteHtmlReport(out.path() + "/report.html", result, d.root + " (" + d.format + ")", panels);
  log.WriteTo(out.path() + "/lvba.log");
  out.Commit();
  return result;
}

}  // namespace lvba
