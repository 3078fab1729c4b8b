#pragma once
// `lvba run`, `lvba demo` and `lvba default-config`.

namespace CLI {
class App;
}

namespace lvba {

void AddRun(CLI::App* app);
void AddDemo(CLI::App* app);
void AddDefaultConfig(CLI::App* app);

}  // namespace lvba
