#include "eq/serve/step_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/io/png.hpp"

namespace eq::serve {
namespace {

std::string step_log_image_name(long step) {
  char name[32];
  std::snprintf(name, sizeof name, "obs/%06ld.png", step);
  return name;
}

}  // namespace

StepLog::StepLog(const std::string& dir, const action::Json& schema) : m_dir(dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "obs", ec);
  if (ec) {
    throw Error("cannot make the log folder " + quote(dir) + ": " + ec.message());
  }
  const std::string lines = (fs::path(dir) / "steps.jsonl").string();
  if (fs::exists(lines)) {
    throw Error("the log folder " + quote(dir) +
                " already holds a steps.jsonl: give a new folder for each run");
  }
  io::AtomicFile schema_file((fs::path(dir) / "schema.json").string());
  schema_file.write(schema.dump(2) + "\n");
  schema_file.commit();
  m_lines = std::fopen(lines.c_str(), "wx");
  if (!m_lines) {
    throw Error("cannot create " + quote(lines) + ": " + std::strerror(errno));
  }
  m_thread = std::thread([this] { run(); });
}

StepLog::~StepLog() {
  close();
}

void StepLog::push(StepEntry entry) {
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    if (m_closing || m_failed) {
      return;
    }
    m_queue.push_back(std::move(entry));
  }
  m_ready.notify_one();
}

void StepLog::close() {
  {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_closing = true;
  }
  m_ready.notify_one();
  if (m_thread.joinable()) {
    m_thread.join();
  }
  if (m_lines) {
    if (std::fclose(m_lines) != 0 && !m_failed) {
      warn("the step log: closing steps.jsonl failed: " + std::string(std::strerror(errno)));
      m_failed = true;
    }
    m_lines = nullptr;
  }
}

bool StepLog::failed() const {
  const std::lock_guard<std::mutex> lock(m_mutex);
  return m_failed;
}

long StepLog::written() const {
  const std::lock_guard<std::mutex> lock(m_mutex);
  return m_written;
}

void StepLog::run() {
  long step = 0;
  for (;;) {
    StepEntry entry;
    {
      std::unique_lock<std::mutex> lock(m_mutex);
      m_ready.wait(lock, [this] { return m_closing || !m_queue.empty(); });
      if (m_queue.empty()) {
        return;  // closing, and everything written
      }
      entry = std::move(m_queue.front());
      m_queue.pop_front();
    }
    try {
      write_step(++step, entry);
    } catch (const std::exception& e) {
      warn("the step log stops at step " + std::to_string(step) + ": " + e.what());
      const std::lock_guard<std::mutex> lock(m_mutex);
      m_failed = true;
      m_queue.clear();
      return;
    }
    const std::lock_guard<std::mutex> lock(m_mutex);
    ++m_written;
  }
}

void StepLog::write_step(long step, const StepEntry& entry) {
  const std::string name = step_log_image_name(step);
  std::string png;
  io::encode_png(entry.observation, 1, png);
  io::AtomicFile image((std::filesystem::path(m_dir) / name).string());
  image.write(png);
  image.commit();

  action::Json line = action::Json::object();
  line["step"] = step;
  line["observation"] = name;
  line["transform"] = entry.transform;
  line["canonical_action"] = entry.canonical_action;
  line["executed_action"] = entry.executed_action;
  if (entry.instruction) {
    line["instruction"] = *entry.instruction;
  }
  if (!entry.image.empty()) {
    line["image"] = entry.image;
  }
  if (!entry.layout.empty()) {
    line["layout"] = entry.layout;
  }
  if (entry.approximate) {
    line["eq_approximate"] = true;
  }
  if (!entry.executed_float32.empty()) {
    line["executed_float32"] = entry.executed_float32;
  }
  if (entry.proxy_ms >= 0) {
    line["proxy_ms"] = std::round(entry.proxy_ms * 1000.0) / 1000.0;
  }
  const std::string text = action::dump_line(line) + "\n";
  if (std::fwrite(text.data(), 1, text.size(), m_lines) != text.size() ||
      std::fflush(m_lines) != 0) {
    throw Error("writing steps.jsonl failed: " + std::string(std::strerror(errno)));
  }
}

}  // namespace eq::serve
