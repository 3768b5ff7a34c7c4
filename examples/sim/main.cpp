// tabletop: a MuJoCo tabletop for learned pick-and-place policies, in closed loop.
//
//   tabletop scenes --seed S --count N [--set SET] [--prefix P]     scenes as JSON Lines
//   tabletop render --scenes FILE [-O DIR]                          their first frames
//   tabletop expert --scenes FILE -O DIR [--demos]                  the scripted expert
//   tabletop run --scenes FILE -O DIR [--timeout S] [--canon OPTS --schema FILE]
//                [--eq-bin DIR] -- COMMAND [ARG...]                 a policy in closed loop
//
// See README.md beside this file for the task, the action and the files each command writes.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "eq/error.hpp"
#include "policy_link.hpp"
#include "scene.hpp"
#include "tabletop.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMaxActions = sim::kBlocks + 2;  // an episode fails after K + 2 actions
std::atomic<bool> g_interrupted{false};

// Bad input: one line on stderr, exit status 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void on_signal(int) {
  g_interrupted = true;
}

std::string shown(const std::string& text) {
  std::string out = text.size() > 100 ? text.substr(0, 100) + "..." : text;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32)
      c = '?';
  return "'" + out + "'";
}

std::uint64_t parse_seed(const std::string& text) {
  std::size_t used = 0;
  unsigned long long value = 0;
  try {
    if (!text.empty() && text[0] != '-')
      value = std::stoull(text, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw BadInput("the seed '" + text + "' is not a whole number from 0 to 2^64-1");
  return value;
}

std::vector<sim::Scene> read_scenes(const std::string& path) {
  std::ifstream file;
  std::istream* in = &std::cin;
  const std::string name = path == "-" ? "standard input" : "'" + path + "'";
  if (path != "-") {
    file.open(path);
    if (!file)
      throw BadInput("cannot read the scene file " + name);
    in = &file;
  }
  std::vector<sim::Scene> scenes;
  std::string line;
  for (int number = 1; std::getline(*in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    try {
      sim::Scene scene = sim::scene_from_json(json::parse(line));
      if (scene.id.empty())
        scene.id = "scene-" + std::to_string(number);
      scenes.push_back(scene);
    } catch (const std::exception& e) {
      throw BadInput(name + " line " + std::to_string(number) + " is not a scene: " + e.what());
    }
  }
  if (in->bad())
    throw BadInput("cannot read the scene file " + name);
  if (scenes.empty())
    throw BadInput("the scene file " + name + " holds no scene");
  return scenes;
}

std::string encode_png(const std::vector<std::uint8_t>& rgba, int size) {
  cv::Mat bgra(size, size, CV_8UC4);
  for (std::size_t p = 0; p < rgba.size(); p += 4) {  // OpenCV's order is BGRA
    bgra.data[p] = rgba[p + 2];
    bgra.data[p + 1] = rgba[p + 1];
    bgra.data[p + 2] = rgba[p];
    bgra.data[p + 3] = rgba[p + 3];
  }
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", bgra, bytes))
    throw std::runtime_error("cannot encode a PNG");
  return std::string(bytes.begin(), bytes.end());
}

// Writes `data` to `path` through a temporary name: the file is whole or absent.
void write_whole(const fs::path& path, const std::string& data) {
  const fs::path temporary = path.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out.flush())
      throw BadInput("cannot write " + temporary.string());
  }
  fs::rename(temporary, path);
}

// Appends one line to `path` in a single write, so that the file holds whole lines only.
void append_line(const fs::path& path, const std::string& line) {
  std::ofstream out(path, std::ios::app | std::ios::binary);
  const std::string text = line + "\n";
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out.flush())
    throw BadInput("cannot write " + path.string());
}

json action_json(const sim::Action& a) {
  return {{"pick", {a.pick_x, a.pick_y}}, {"place", {a.place_x, a.place_y}}, {"yaw", a.yaw}};
}

// An action from a policy's line; throws std::invalid_argument saying what is wrong.
sim::Action parse_action(const std::string& line, const sim::Tabletop& table) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    throw std::invalid_argument("it is not JSON");
  }
  if (!j.is_object())
    throw std::invalid_argument("it is not a JSON object");
  auto point = [&](const char* key, double& x, double& y) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array() || it->size() != 2 || !(*it)[0].is_number() ||
        !(*it)[1].is_number() || !std::isfinite((*it)[0].get<double>()) ||
        !std::isfinite((*it)[1].get<double>()))
      throw std::invalid_argument(std::string("its \"") + key +
                                  "\" is not [x, y] of two finite numbers");
    x = (*it)[0].get<double>();
    y = (*it)[1].get<double>();
    const auto w = table.pixel_to_world(x, y, sim::kPickHeight);
    if (std::abs(w[0]) > 0.5 || std::abs(w[1]) > 0.5)
      throw std::invalid_argument(std::string("its \"") + key + "\" [" + std::to_string(x) + ", " +
                                  std::to_string(y) + "] is off the table");
  };
  sim::Action a{};
  point("pick", a.pick_x, a.pick_y);
  point("place", a.place_x, a.place_y);
  const auto yaw = j.find("yaw");
  if (yaw == j.end() || !yaw->is_number() || !std::isfinite(yaw->get<double>()))
    throw std::invalid_argument("its \"yaw\" is not a finite number (radians)");
  a.yaw = yaw->get<double>();
  return a;
}

json block_states(const sim::Tabletop& table) {
  json out = json::array();
  for (const sim::BlockState& s : table.blocks())
    out.push_back({{"distance_m", s.distance},
                   {"yaw_error_deg", s.yaw_error * 180 / sim::kPi},
                   {"tilt_deg", s.tilt * 180 / sim::kPi},
                   {"placed", s.placed}});
  return out;
}

fs::path output_dir(const std::string& dir, bool must_be_new_log) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw BadInput("cannot make the folder '" + dir + "'");
  if (must_be_new_log && fs::exists(fs::path(dir) / "episodes.jsonl"))
    throw BadInput("'" + dir + "' already holds a run (episodes.jsonl); give a new folder");
  return dir;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// -- commands --------------------------------------------------------------------------------

int cmd_scenes(const std::string& seed_text, int count, const std::string& set_text,
               std::string prefix) {
  const std::uint64_t seed = parse_seed(seed_text);
  sim::SetSpec set;
  try {
    set = sim::parse_set(set_text);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  if (count < 1)
    throw BadInput("--count " + std::to_string(count) + " is not at least 1");
  if (prefix.empty())
    prefix = set_text + "-";
  std::string out;
  for (int n = 0; n < count; ++n) {
    json j = sim::to_json(sim::sample_scene(seed, n, set, prefix));
    j["seed"] = seed;
    j["set"] = set_text;
    out += j.dump() + "\n";
  }
  std::cout << out << std::flush;
  return 0;
}

int cmd_render(const std::string& scenes_path, const std::string& dir, int size) {
  const auto scenes = read_scenes(scenes_path);
  if (!dir.empty())
    output_dir(dir, false);
  sim::Tabletop table(size);
  for (const sim::Scene& scene : scenes) {
    table.reset(scene);
    const std::string png = encode_png(table.observe(), size);
    if (dir.empty()) {
      std::cout.write(png.data(), static_cast<std::streamsize>(png.size()));
    } else {
      write_whole(fs::path(dir) / (scene.id + ".png"), png);
      std::cout << json{{"image", scene.id + ".png"}, {"scene", scene.id}}.dump() << "\n";
    }
  }
  std::cout.flush();
  return 0;
}

int cmd_expert(const std::string& scenes_path, const std::string& dir, int size, bool demos) {
  const auto scenes = read_scenes(scenes_path);
  const fs::path out = output_dir(dir, true);
  sim::Tabletop table(size);
  int successes = 0;
  for (std::size_t e = 0; e < scenes.size() && !g_interrupted; ++e) {
    const sim::Scene& scene = scenes[e];
    table.reset(scene);
    std::vector<std::pair<std::string, std::string>> files;  // name, bytes
    std::string lines;
    int actions = 0;
    char stem[32];
    while (!table.success() && actions < kMaxActions) {
      sim::Action action{};
      if (!table.expert_action(action))
        break;
      ++actions;
      std::snprintf(stem, sizeof stem, "%04zu-%d", e, actions);
      const std::string name = std::string(stem) + ".png";
      if (demos)
        files.emplace_back(name, encode_png(table.observe(), size));
      table.execute(action);
      lines += json{{"image", name},
                    {"action", action_json(action)},
                    {"scene", scene.id},
                    {"step", actions}}
                   .dump() +
               "\n";
    }
    const bool ok = table.success();
    successes += ok;
    if (demos && ok) {  // demonstrations are the successful episodes
      for (const auto& [name, bytes] : files)
        write_whole(out / name, bytes);
      append_line(out / "demos.jsonl", lines.substr(0, lines.size() - 1));
    }
    append_line(out / "episodes.jsonl", json{{"episode", e},
                                             {"scene", scene.id},
                                             {"turn", scene.turn},
                                             {"success", ok},
                                             {"actions", actions},
                                             {"blocks", block_states(table)}}
                                            .dump());
  }
  const json summary{{"episodes", scenes.size()}, {"successes", successes}};
  std::cout << summary.dump() << std::endl;
  std::fprintf(stderr, "tabletop expert: %zu episodes, %d successes (%.0f %%)\n", scenes.size(),
               successes, 100.0 * successes / static_cast<double>(scenes.size()));
  return g_interrupted ? 130 : 0;
}

struct RunOptions {
  std::string scenes, dir;
  int size = 96;
  double timeout = 30;
  std::string canon, schema, eq_bin;
  std::vector<std::string> command;
};

std::string find_tool(const std::string& eq_bin, const std::string& name) {
  if (!eq_bin.empty()) {
    const fs::path p = fs::path(eq_bin) / name;
    if (::access(p.c_str(), X_OK) != 0)
      throw BadInput("there is no " + name + " in '" + eq_bin + "'");
    return p.string();
  }
  return name;
}

int cmd_run(const RunOptions& o) {
  const auto scenes = read_scenes(o.scenes);
  if (o.command.empty())
    throw BadInput("no policy COMMAND after --");
  sim::LinkOptions link_options;
  link_options.command = o.command;
  link_options.timeout_seconds = o.timeout;
  if (!o.canon.empty()) {
    if (o.schema.empty())
      throw BadInput("--canon needs --schema (eq-uncanon's action schema)");
    std::istringstream words(o.canon);
    std::vector<std::string> canon;
    for (std::string w; words >> w;)
      canon.push_back(w);
    link_options.canon = canon;
    link_options.schema = fs::absolute(o.schema).string();
    if (!fs::exists(o.schema))
      throw BadInput("cannot read the schema '" + o.schema + "'");
    link_options.eq_canon = find_tool(o.eq_bin, "eq-canon");
    link_options.eq_uncanon = find_tool(o.eq_bin, "eq-uncanon");
  }
  const fs::path out = output_dir(o.dir, true);
  const fs::path log = out / "log";
  fs::create_directories(log);
  link_options.fifo_dir = (out / ".fifo").string();
  fs::create_directories(link_options.fifo_dir);
  sim::Tabletop table(o.size);
  sim::PolicyLink link(link_options);
  int successes = 0, faults = 0;
  std::size_t done = 0;
  for (std::size_t e = 0; e < scenes.size() && !g_interrupted; ++e) {
    const sim::Scene& scene = scenes[e];
    const auto started = std::chrono::steady_clock::now();
    table.reset(scene);
    std::vector<std::pair<std::string, std::string>> files;
    std::string lines;
    std::string fault;
    json timing = json::array();
    int actions = 0;
    char stem[32];
    while (!table.success() && actions < kMaxActions && !g_interrupted) {
      ++actions;
      std::snprintf(stem, sizeof stem, "%04zu-%d", e, actions);
      const std::string name = std::string(stem) + ".png";
      auto t = std::chrono::steady_clock::now();
      const std::string png = encode_png(table.observe(), o.size);
      const double render_ms = ms_since(t);
      const std::string context =
          "episode " + std::to_string(e) + " (" + scene.id + ") step " + std::to_string(actions);
      sim::Exchange answer;
      t = std::chrono::steady_clock::now();
      try {
        answer = link.step(png, context);
      } catch (const eq::Error& err) {
        fault = context + ": " + err.what() + "; the episode fails and the policy is restarted";
        break;
      }
      sim::Action action{};
      try {
        action = parse_action(answer.answer, table);
      } catch (const std::invalid_argument& err) {
        link.drop(answer);
        fault = context + ": the policy answered " + shown(answer.answer) +
                ", which is not an action: " + err.what() + "; the episode fails" +
                (link.wrapped() ? " and the pipeline is restarted" : "");
        break;
      }
      std::string executed = answer.answer;
      if (link.wrapped()) {
        try {
          executed = link.map_back(answer, context);
          action = parse_action(executed, table);
        } catch (const eq::Error& err) {
          fault = context + ": " + err.what() + "; the episode fails and the policy is restarted";
          break;
        } catch (const std::invalid_argument& err) {
          fault = context + ": eq-uncanon answered " + shown(executed) +
                  ", which is not an action: " + err.what() + "; the episode fails";
          break;
        }
      }
      const double policy_ms = ms_since(t);
      t = std::chrono::steady_clock::now();
      const sim::ActionResult result = table.execute(action);
      const double physics_ms = ms_since(t);
      json step{{"episode", e}, {"scene", scene.id}, {"step", actions}, {"observation", name}};
      if (link.wrapped()) {
        try {
          step["transform"] = json::parse(answer.record);
        } catch (const json::exception&) {
          fault = context + ": eq-canon's record is not JSON: " + shown(answer.record);
          break;
        }
        step["canonical_action"] = json::parse(answer.answer);
      }
      step["executed_action"] = json::parse(executed);
      step["gripped"] = result.gripped;
      step["blocks"] = block_states(table);
      files.emplace_back(name, png);
      lines += step.dump() + "\n";
      timing.push_back({{"render_ms", render_ms},
                        {"policy_ms", policy_ms},
                        {"physics_ms", physics_ms},
                        {"sim_s", result.sim_seconds}});
    }
    if (g_interrupted)
      break;  // this episode is not written: the log holds whole ones only
    const bool ok = fault.empty() && table.success();
    std::snprintf(stem, sizeof stem, "%04zu-final.png", e);
    files.emplace_back(stem, encode_png(table.observe(), o.size));
    successes += ok;
    if (!fault.empty()) {
      ++faults;
      std::fprintf(stderr, "tabletop: %s\n", fault.c_str());
    }
    for (const auto& [name, bytes] : files)
      write_whole(log / name, bytes);
    char log_name[32];
    std::snprintf(log_name, sizeof log_name, "%04zu.jsonl", e);
    write_whole(log / log_name, lines);
    json summary{{"episode", e},
                 {"scene", scene.id},
                 {"turn", scene.turn},
                 {"success", ok},
                 {"actions", actions},
                 {"log", std::string("log/") + log_name},
                 {"final_observation", std::string("log/") + stem},
                 {"blocks", block_states(table)},
                 {"timing", timing},
                 {"seconds", ms_since(started) / 1000}};
    summary["fault"] = fault.empty() ? json(nullptr) : json(fault);
    append_line(out / "episodes.jsonl", summary.dump());
    ++done;
  }
  if (!g_interrupted) {
    try {
      link.finish();
    } catch (const eq::Error& err) {
      std::fprintf(stderr, "tabletop: at the end of the run: %s\n", err.what());
    }
  }
  std::error_code ec;
  fs::remove_all(link_options.fifo_dir, ec);
  const json summary{
      {"episodes", done}, {"successes", successes}, {"faults", faults}, {"starts", link.starts()}};
  std::cout << summary.dump() << std::endl;
  std::fprintf(stderr, "tabletop run: %zu episodes, %d successes, %d faults, %d policy starts\n",
               done, successes, faults, link.starts());
  return g_interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tabletop: a MuJoCo tabletop for learned pick-and-place policies, in closed loop"};
  app.require_subcommand(1);
  int size = 96;
  app.add_option("--size", size, "frame side in pixels (96 or 128)")
      ->check(CLI::IsMember({96, 128}));

  std::string seed, set = "seen", prefix;
  int count = 1;
  auto* scenes = app.add_subcommand("scenes", "sample scenes from a seed (JSON Lines)");
  scenes->add_option("--seed", seed, "the seed (0 to 2^64-1)")->required();
  scenes->add_option("--count", count, "how many scenes");
  scenes->add_option("--set", set, "seen, unseen-90, unseen-any or angle:DEGREES");
  scenes->add_option("--prefix", prefix, "scene ids start with it (default SET-)");

  std::string scene_file, dir;
  bool demos = false;
  auto* render = app.add_subcommand("render", "render each scene's first frame");
  render->add_option("--scenes", scene_file, "scene file (JSON Lines; - for stdin)")->required();
  render->add_option("-O,--out", dir, "write DIR/ID.png (default: a PNG stream on stdout)");

  auto* expert = app.add_subcommand("expert", "play the scripted expert");
  expert->add_option("--scenes", scene_file, "scene file")->required();
  expert->add_option("-O,--out", dir, "output folder")->required();
  expert->add_flag("--demos", demos, "write the demonstrations (PNG + action records)");

  RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "play a policy command in closed loop");
  run_cmd->add_option("--scenes", run.scenes, "scene file")->required();
  run_cmd->add_option("-O,--out", run.dir, "output folder (new)")->required();
  run_cmd->add_option("--timeout", run.timeout, "seconds per step (default 30)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--canon", run.canon, "wrap: eq-canon's orbit and scorer options");
  run_cmd->add_option("--schema", run.schema, "wrap: eq-uncanon's action schema file");
  run_cmd->add_option("--eq-bin", run.eq_bin, "where eq-canon and eq-uncanon are (default PATH)");
  run_cmd->add_option("command", run.command, "the policy command and its arguments (after --)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0)
      return app.exit(e);
    std::fprintf(stderr, "tabletop: %s\n", e.what());
    return 2;
  }
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    if (*scenes)
      return cmd_scenes(seed, count, set, prefix);
    if (*render)
      return cmd_render(scene_file, dir, size);
    if (*expert)
      return cmd_expert(scene_file, dir, size, demos);
    run.size = size;
    return cmd_run(run);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "tabletop: %s\n", e.what());
  } catch (const eq::Error& e) {
    std::fprintf(stderr, "tabletop: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tabletop: %s\n", e.what());
  }
  return 2;
}
