#include "cli/commands.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <map>
#include <memory>

#include "colmap_io/model_io.h"
#include "util/error.h"

namespace lvba {
namespace {

constexpr const char* kVersion = "0.1.0";

void AddConvertModel(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "convert-model",
      "Read a COLMAP sparse model (.bin or .txt, with lvba side files) and write it as BIN, TXT "
      "or both");
  struct Options {
    std::string input, output, type = "BOTH";
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--input", opt->input, "model folder to read")->required();
  cmd->add_option("--output", opt->output, "model folder to write (created if missing)")
      ->required();
  cmd->add_option("--output-type", opt->type, "BIN, TXT or BOTH")
      ->check(CLI::IsMember({"BIN", "TXT", "BOTH"}))
      ->capture_default_str();
  cmd->callback([opt] {
    const Reconstruction reconstruction = ReadModel(opt->input);
    const std::map<std::string, ModelFormat> formats = {
        {"BIN", ModelFormat::kBinary}, {"TXT", ModelFormat::kText}, {"BOTH", ModelFormat::kBoth}};
    WriteModel(opt->output, reconstruction, formats.at(opt->type));
    std::cout << "convert-model: " << reconstruction.Cameras().size() << " cameras, "
              << reconstruction.Images().size() << " images, "
              << reconstruction.Points3D().size() << " points -> " << opt->output << "\n";
  });
}

}  // namespace

int RunCommandLine(int argc, char** argv) {
  CLI::App app{
      "lvba: LiDAR-Visual Bundle Adjustment (Li et al. 2024). Turns LiDAR scans, images and rough "
      "poses into refined camera poses, exposures, a COLMAP model and a coloured map."};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(0, 1);
  AddConvertModel(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const Error& e) {
    std::cerr << "lvba: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lvba: internal error: " << e.what() << "\n";
    return 1;
  }
  if (app.get_subcommands().empty()) std::cout << app.help();
  return 0;
}

}  // namespace lvba
