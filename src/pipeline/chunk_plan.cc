#include "pipeline/chunk_plan.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_lines.h"
#include "util/readable_file.h"

namespace lvba {

std::string ChunkPlanOptions::Check() const {
  if (chunk_frames < 2) return "--chunk must be at least 2 frames";
  if (overlap_frames < 1 || overlap_frames >= chunk_frames) {
    return "--overlap must be at least 1 frame (the merge needs shared frames) and less than --chunk";
  }
  return "";
}

ChunkPlan PlanChunks(const Dataset& dataset, const ChunkPlanOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  ChunkPlan plan;
  plan.dataset = std::filesystem::absolute(dataset.root).lexically_normal().string();
  plan.format = dataset.format;
  plan.overlap_frames = options.overlap_frames;
  // Chunks count shots and hold whole shots, so that a rig's shot is never split (with one
  // camera a shot is one frame). Camera frames are sorted by time, a shot's images contiguous.
  const size_t n = dataset.camera_frames.size();
  const bool rig = dataset.rig.cameras.size() > 1;
  std::vector<size_t> shot_start;  // camera frame index of each shot's first image
  std::set<uint32_t> seen;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t shot = rig ? dataset.camera_frames[i].shot : static_cast<uint32_t>(i);
    if (i > 0 && rig && shot == dataset.camera_frames[i - 1].shot) continue;
    if (!seen.insert(shot).second) {
      throw FormatError(dataset.root + ": camera frame " + dataset.camera_frames[i].name + " belongs to shot " +
                        std::to_string(shot) + ", whose other images are not next to it in time; chunk the cameras "
                        "separately or run the recording whole");
    }
    shot_start.push_back(i);
  }
  const size_t shots = shot_start.size();
  auto frame_of = [&](size_t shot) { return shot < shots ? shot_start[shot] : n; };
  const size_t size = static_cast<size_t>(options.chunk_frames);
  const size_t step = size - static_cast<size_t>(options.overlap_frames);
  const size_t min_last = static_cast<size_t>(options.overlap_frames) + step / 2;
  for (size_t first = 0; first < shots; first += step) {
    const size_t last = std::min(first + size, shots);
    if (!plan.chunks.empty() && last - first < min_last) {
      plan.chunks.back().last = frame_of(last);  // a short tail, mostly overlap, joins the chunk before
    } else {
      plan.chunks.push_back({frame_of(first), frame_of(last), {}});
    }
    if (last == shots) break;
  }

  for (Chunk& c : plan.chunks) {
    for (size_t i = c.first; i < c.last; ++i) c.images.push_back(dataset.camera_frames[i].name);
  }
  return plan;
}

std::string ChunkImagesPath(const std::string& dir, size_t chunk) {
  char name[48];
  std::snprintf(name, sizeof(name), "/chunk_%03zu.images", chunk);
  return dir + name;
}

std::string ChunkRunDir(const std::string& dir, size_t chunk) {
  char name[48];
  std::snprintf(name, sizeof(name), "/run_%03zu", chunk);
  return dir + name;
}

void WriteChunkPlan(const std::string& dir, const ChunkPlan& plan) {
  std::filesystem::create_directories(dir);
  nlohmann::json chunks = nlohmann::json::array();
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const Chunk& c = plan.chunks[k];
    AtomicFile list(ChunkImagesPath(dir, k));
    list.stream() << "# chunk " << k << ": camera frames " << c.first << ".." << c.last - 1 << " of " << plan.dataset << "\n";
    for (const std::string& name : c.images) list.stream() << name << "\n";
    list.Commit();
    chunks.push_back({{"first", c.first}, {"last", c.last}, {"images", ChunkImagesPath("", k).substr(1)}});
  }
  AtomicFile all(dir + "/all.images");
  all.stream() << "# every planned camera frame of " << plan.dataset << " (for lvba merge-chunks)\n";
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const Chunk& c = plan.chunks[k];
    const size_t from = k == 0 ? 0 : plan.chunks[k - 1].last - c.first;
    for (size_t i = from; i < c.images.size(); ++i) all.stream() << c.images[i] << "\n";
  }
  all.Commit();
  const nlohmann::json j = {{"dataset", plan.dataset}, {"format", plan.format},
                            {"overlap_frames", plan.overlap_frames}, {"chunks", chunks}};
  AtomicFile file(dir + "/plan.json");
  file.stream() << j.dump(2) << "\n";
  file.Commit();
}

ChunkPlan ReadChunkPlan(const std::string& dir) {
  const std::string path = dir + "/plan.json";
  RequireReadableFile(path, "the chunk plan (written by lvba chunk-plan)");
  std::ifstream file(path);
  if (!file) throw IoError(path + ": chunk plan not found (written by lvba chunk-plan)");
  ChunkPlan plan;
  try {
    const nlohmann::json j = nlohmann::json::parse(file);
    plan.dataset = j.at("dataset").get<std::string>();
    plan.format = j.at("format").get<std::string>();
    plan.overlap_frames = j.at("overlap_frames").get<int>();
    for (const auto& c : j.at("chunks")) {
      Chunk chunk{c.at("first").get<size_t>(), c.at("last").get<size_t>(), {}};
      if (chunk.last <= chunk.first) throw FormatError(path + ": a chunk with last <= first");
      TextLineReader reader(dir + "/" + c.at("images").get<std::string>());
      std::string line;
      while (reader.NextDataLine(&line)) chunk.images.push_back(Trim(line));
      if (chunk.images.size() != chunk.last - chunk.first) {
        reader.Fail("lists " + std::to_string(chunk.images.size()) + " images, plan.json says " +
                    std::to_string(chunk.last - chunk.first));
      }
      plan.chunks.push_back(std::move(chunk));
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path + ": " + e.what());
  }
  if (plan.chunks.empty()) throw FormatError(path + ": no chunks");
  for (size_t k = 1; k < plan.chunks.size(); ++k) {
    if (plan.chunks[k].first >= plan.chunks[k - 1].last || plan.chunks[k].first <= plan.chunks[k - 1].first) {
      throw FormatError(path + ": chunk " + std::to_string(k) + " does not overlap the one before");
    }
  }
  return plan;
}

std::vector<size_t> FrameOwners(const ChunkPlan& plan, const std::vector<uint32_t>& shots) {
  const size_t n = plan.chunks.back().last;
  if (!shots.empty() && shots.size() != n) throw std::invalid_argument("FrameOwners: one shot per planned camera frame");
  std::vector<size_t> owner(n, 0);
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const Chunk& c = plan.chunks[k];
    // Frames before the middle of the overlap with the previous chunk stay with that chunk, and
    // so does the rest of a shot the middle falls into.
    size_t from = k == 0 ? c.first : (c.first + plan.chunks[k - 1].last + 1) / 2;
    while (!shots.empty() && from > c.first && from < n && shots[from] == shots[from - 1]) ++from;
    for (size_t i = from; i < c.last; ++i) owner[i] = k;
  }
  return owner;
}

}  // namespace lvba
